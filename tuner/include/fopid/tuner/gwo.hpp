// Grey wolf optimizer exactly as Rezali et al. (2023), Table 1, and Mirjalili, Mirjalili &
// Lewis (2014), "Grey Wolf Optimizer", Adv. Eng. Softw. 69, eqs. (3.1)–(3.7), as a pagmo
// user-defined algorithm (UDA).
//
// One iteration t = 0 .. G−1 (G = generations), the whole pack updated synchronously:
//   a = 2 − 2 t / G                              (linear from 2 towards 0, Mirjalili's code)
//   for every wolf X and dimension d, for each leader L ∈ {α, β, δ}, fresh r1, r2 ~ U[0, 1):
//     A = 2 a r1 − a,  C = 2 r2,  D = |C X_L,d − X_d|,  X_L' = X_L,d − A D      (3.3)–(3.6)
//   X_d ← (X_α' + X_β' + X_δ') / 3, clamped to the bounds                       (3.7)
//   then the pack is evaluated (in one batch: ParallelBfe), and α, β, δ become the three best
//   of {α, β, δ} ∪ pack (the three best positions seen so far; ties keep the older leader).
// Random numbers are drawn in the order wolf, dimension, leader (r1 then r2) from one
// std::mt19937 seeded by `seed`, and evaluated fitnesses are stored by index, so the result
// does not depend on the thread count.
//
// pagmo's own pagmo::gwo moves wolves one at a time with the leaders of the previous
// iteration and evaluates them one by one (no batch evaluation); this class is the Table 1
// variant and is the tuner's default.
//
// Usage
//   pagmo::population pop{problem, pagmo::bfe{ParallelBfe{threads}}, 30, seed};
//   fopid::tuner::Gwo gwo({.generations = 100, .seed = seed, .threads = threads});
//   pop = pagmo::algorithm{gwo}.evolve(pop);     // or gwo.evolve(pop)
// GwoOptions::observer sees every evaluated pack (iteration 0 = the initial population);
// GwoOptions::stop (if set and true) ends the run at the next iteration boundary.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <pagmo/population.hpp>
#include <pagmo/types.hpp>

namespace fopid::tuner {

// The state after one evaluation of the pack.
struct GwoIteration {
  unsigned iteration = 0;         // 0 = initial population, then 1 .. generations
  double a = 2.0;                 // the a used to move the pack into these positions (2 at 0)
  unsigned long long fevals = 0;  // the problem's evaluation count so far
  const std::vector<pagmo::vector_double>* positions = nullptr;  // the pack
  const std::vector<double>* fitness = nullptr;                  // its fitness, by wolf
  pagmo::vector_double leader_x[3];                              // α, β, δ after this evaluation
  double leader_f[3] = {0.0, 0.0, 0.0};
};

struct GwoOptions {
  unsigned generations = 100;  // iterations G (fitness evaluations: pop · G after the initial)
  unsigned seed = 1;           // the algorithm's random stream
  int threads = 0;             // batch evaluation threads, 0 = all cores
  std::function<void(const GwoIteration&)> observer;  // optional
  const std::atomic<bool>* stop = nullptr;            // optional, checked between iterations
};

class Gwo {
 public:
  Gwo() = default;
  explicit Gwo(GwoOptions options) : options_(std::move(options)) {}

  // Needs a single-objective, unconstrained, box-bounded problem and a pack of >= 3 wolves.
  pagmo::population evolve(pagmo::population pop) const;
  void set_seed(unsigned seed) { options_.seed = seed; }
  std::string get_name() const { return "GWO (Table 1, synchronous pack update)"; }

  const GwoOptions& options() const { return options_; }

 private:
  GwoOptions options_;
};

}  // namespace fopid::tuner
