// See fopid/tuner/global.hpp.
#include "fopid/tuner/global.hpp"

#include <chrono>
#include <stdexcept>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>

#include "fopid/tuner/gwo.hpp"
#include "fopid/tuner/parallel.hpp"

namespace fopid::tuner {

std::string to_string(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kGwo:
      return "gwo";
    case Algorithm::kSga:
      return "sga";
    case Algorithm::kPso:
      return "pso";
    case Algorithm::kDe:
      return "de";
    case Algorithm::kCmaes:
      return "cmaes";
  }
  return "?";
}

std::optional<Algorithm> parse_algorithm(const std::string& name) {
  for (Algorithm a :
       {Algorithm::kGwo, Algorithm::kSga, Algorithm::kPso, Algorithm::kDe, Algorithm::kCmaes}) {
    if (to_string(a) == name) return a;
  }
  return std::nullopt;
}

void SolveGlobal(const GlobalOptions& options, const pagmo::problem& problem,
                 GlobalSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("SolveGlobal: null summary");
  *summary = {};
  if (options.population < 5 &&
      (options.algorithm == Algorithm::kCmaes || options.algorithm == Algorithm::kDe)) {
    throw std::invalid_argument("SolveGlobal: de and cmaes need a population of at least 5");
  }
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  const pagmo::bfe bfe{ParallelBfe{options.threads}};
  pagmo::population pop{problem, bfe, options.population, options.seed};
  const unsigned long long fevals0 = 0;
  auto record = [&](unsigned iteration) {
    HistoryPoint h;
    h.iteration = iteration;
    h.fevals = pop.get_problem().get_fevals() - fevals0;
    h.best_cost = pop.champion_f()[0];
    h.wall_seconds = elapsed();
    summary->history.push_back(h);
    if (options.progress) options.progress(h);
  };
  auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };

  if (options.algorithm == Algorithm::kGwo) {
    record(0);
    GwoOptions g;
    g.generations = options.generations;
    g.seed = options.seed;
    g.threads = options.threads;
    g.stop = options.stop;
    g.observer = [&](const GwoIteration& it) {
      if (it.iteration == 0) return;
      HistoryPoint h;
      h.iteration = it.iteration;
      h.fevals = it.fevals;
      h.best_cost = it.leader_f[0];
      h.wall_seconds = elapsed();
      summary->history.push_back(h);
      if (options.progress) options.progress(h);
    };
    pop = Gwo(g).evolve(pop);
    summary->interrupted = summary->history.back().iteration < options.generations;
  } else {
    pagmo::algorithm algo;
    const unsigned seed = options.seed;
    switch (options.algorithm) {
      case Algorithm::kSga:
        algo = pagmo::algorithm{
            pagmo::sga(1u, .90, 1., 0.02, 1., 2u, "exponential", "polynomial", "tournament", seed)};
        break;
      case Algorithm::kPso: {
        pagmo::pso_gen pso(1u, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, true, seed);
        pso.set_bfe(bfe);
        algo = pagmo::algorithm{pso};
        break;
      }
      case Algorithm::kDe:
        algo = pagmo::algorithm{pagmo::de(1u, 0.8, 0.9, 2u, 0.0, 0.0, seed)};
        break;
      case Algorithm::kCmaes:
        algo = pagmo::algorithm{pagmo::cmaes(1u, -1, -1, -1, -1, 0.5, 0.0, 0.0, true, true, seed)};
        break;
      case Algorithm::kGwo:
        break;
    }
    record(0);
    for (unsigned g = 1; g <= options.generations; ++g) {
      if (stopped()) {
        summary->interrupted = true;
        break;
      }
      pop = algo.evolve(pop);
      record(g);
    }
  }
  summary->best_x = pop.champion_x();
  summary->best_f = pop.champion_f()[0];
  summary->fevals = pop.get_problem().get_fevals();
  summary->wall_seconds = elapsed();
}

}  // namespace fopid::tuner
