// The global stage: GWO (Table 1, the default) or a pagmo baseline on any pagmo problem, one
// generation at a time, recording the best cost and the evaluation count per iteration.
//
// Baselines (pagmo 2.18), all with the same population size and number of generations, hence
// the same number of fitness evaluations (pop · (generations + 1) including the initial
// population; cmaes evaluates λ = pop per generation):
//   kSga    pagmo::sga   (defaults: exponential crossover, polynomial mutation, tournament)
//   kPso    pagmo::pso_gen (velocities remembered between generations, batch evaluation)
//   kDe     pagmo::de    (rand/1/exp, F 0.8, CR 0.9)
//   kCmaes  pagmo::cmaes (memory on, bounds forced)
// The initial population is drawn by pagmo from `seed` and evaluated in one parallel batch.
// GWO and pso_gen evaluate every generation in parallel (ParallelBfe); sga, de and cmaes have
// no batch interface in pagmo 2.18 and evaluate serially inside evolve().
//
// The optimisers are a registry (kAlgorithms in global.cpp): one row per optimiser with its
// name, description, whether it evaluates in batch, its minimum population and a factory
// returning the type-erased pagmo::algorithm. parse_algorithm, to_string, algorithm_names (the
// CLI's --algorithm choices and help), registered_algorithms and SolveGlobal derive from it.
// Adding an optimiser: an enumerator at the end of `Algorithm` and one row of kAlgorithms (a
// static_assert checks the rows follow the enum). Its factory gets the options and an
// AlgorithmContext (the batch evaluator, and a reporter for optimisers that run every generation
// in one evolve() call, whole_run = true, like GWO whose a decays over the whole run).
//
// Usage
//   fopid::tuner::GlobalOptions o;  o.population = 30;  o.generations = 100;
//   fopid::tuner::GlobalSummary s;
//   fopid::tuner::SolveGlobal(o, pagmo::problem{udp}, &s);
//   s.best_x, s.best_f, s.history
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

namespace fopid::tuner {

// One enumerator per row of the registry (global.cpp, kAlgorithms), in the same order.
enum class Algorithm { kGwo, kSga, kPso, kDe, kCmaes };

std::string to_string(Algorithm algorithm);
// A registered name ("gwo", "sga", "pso", "de", "cmaes"); nullopt otherwise.
std::optional<Algorithm> parse_algorithm(const std::string& name);

struct HistoryPoint {
  unsigned iteration = 0;         // 0 = initial population
  unsigned long long fevals = 0;  // cumulative fitness evaluations
  double best_cost = 0.0;         // best cost seen so far
  double wall_seconds = 0.0;      // since the start of the stage
};

struct GlobalOptions {
  Algorithm algorithm = Algorithm::kGwo;
  unsigned population = 30;    // wolves / individuals (>= 5 for cmaes and de)
  unsigned generations = 100;  // iterations after the initial population
  unsigned seed = 1;           // initial population and the algorithm's stream
  int threads = 0;             // 0 = all cores
  // Called after every iteration (also the initial population).
  std::function<void(const HistoryPoint&)> progress;
  const std::atomic<bool>* stop = nullptr;  // checked between iterations
};

struct GlobalSummary {
  pagmo::vector_double best_x;
  double best_f = 0.0;
  std::vector<HistoryPoint> history;
  unsigned long long fevals = 0;
  // Of the fevals, those a TuningProblem answered from its evaluation cache without simulating
  // (ProblemOptions::evaluation_cache_size; 0 for other problems).
  unsigned long long repeats = 0;
  double wall_seconds = 0.0;
  bool interrupted = false;
};

// What SolveGlobal hands an optimiser's factory besides the options.
struct AlgorithmContext {
  const pagmo::bfe* bfe = nullptr;  // the batch evaluator of the population (ParallelBfe)
  // For whole_run optimisers: call after evaluating generation `iteration` (1 .. generations)
  // with the problem's evaluation count and the best cost so far.
  std::function<void(unsigned iteration, unsigned long long fevals, double best_cost)> report;
};

// A registered optimiser.
struct AlgorithmInfo {
  Algorithm algorithm = Algorithm::kGwo;
  std::string_view name;         // --algorithm value, result.json "algorithm"
  std::string_view description;  // one line for the help
  bool batch = false;            // evaluates a generation in one parallel batch
  bool whole_run = false;        // one evolve() runs every generation (reports via context)
  unsigned min_population = 3;
  pagmo::algorithm (*make)(const GlobalOptions& options, const AlgorithmContext& context) = nullptr;
};

// Every registered optimiser, in registration (= enum) order.
std::span<const AlgorithmInfo> registered_algorithms();
const AlgorithmInfo& algorithm_info(Algorithm algorithm);
// The registered names joined by `separator`: "gwo, sga, pso, de, cmaes".
std::string algorithm_names(std::string_view separator = ", ");

// std::invalid_argument "<caller>: <optimiser> needs a population of at least N" when
// options.population is below the optimiser's minimum (SolveGlobal, SolveSideBySide).
void check_population(const GlobalOptions& options, std::string_view caller);

// Throws std::invalid_argument for a null summary or a population below the optimiser's
// minimum.
void SolveGlobal(const GlobalOptions& options, const pagmo::problem& problem,
                 GlobalSummary* summary);

}  // namespace fopid::tuner
