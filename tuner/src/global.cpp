// See fopid/tuner/global.hpp.
#include "fopid/tuner/global.hpp"

#include <chrono>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>

#include "fopid/tuner/gwo.hpp"
#include "fopid/tuner/parallel.hpp"
#include "fopid/tuner/problem.hpp"

namespace fopid::tuner {

namespace {

// The registry: one row per optimiser (see global.hpp). The pagmo parameters are those of the
// baselines documented in global.hpp; the seed is the run's, so results depend on it only.
constexpr AlgorithmInfo kAlgorithms[] = {
    {Algorithm::kGwo, "gwo", "Grey Wolf Optimizer, Table 1 (default)", true, true, 3,
     [](const GlobalOptions& o, const AlgorithmContext& c) {
       GwoOptions g;
       g.generations = o.generations;
       g.seed = o.seed;
       g.threads = o.threads;
       g.stop = o.stop;
       auto report = c.report;
       g.observer = [report](const GwoIteration& it) {
         if (it.iteration != 0 && report) report(it.iteration, it.fevals, it.leader_f[0]);
       };
       return pagmo::algorithm{Gwo(g)};
     }},
    {Algorithm::kSga, "sga", "pagmo sga (exponential crossover, polynomial mutation)", false, false,
     3,
     [](const GlobalOptions& o, const AlgorithmContext&) {
       return pagmo::algorithm{pagmo::sga(1u, .90, 1., 0.02, 1., 2u, "exponential", "polynomial",
                                          "tournament", o.seed)};
     }},
    {Algorithm::kPso, "pso", "pagmo pso_gen (batch evaluation)", true, false, 3,
     [](const GlobalOptions& o, const AlgorithmContext& c) {
       pagmo::pso_gen pso(1u, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, true, o.seed);
       pso.set_bfe(c.bfe != nullptr ? *c.bfe : pagmo::bfe{ParallelBfe{o.threads}});
       return pagmo::algorithm{pso};
     }},
    {Algorithm::kDe, "de", "pagmo de (rand/1/exp, F 0.8, CR 0.9)", false, false, 5,
     [](const GlobalOptions& o, const AlgorithmContext&) {
       return pagmo::algorithm{pagmo::de(1u, 0.8, 0.9, 2u, 0.0, 0.0, o.seed)};
     }},
    {Algorithm::kCmaes, "cmaes", "pagmo cmaes (memory on, bounds forced)", false, false, 5,
     [](const GlobalOptions& o, const AlgorithmContext&) {
       return pagmo::algorithm{pagmo::cmaes(1u, -1, -1, -1, -1, 0.5, 0.0, 0.0, true, true, o.seed)};
     }},
};

constexpr bool rows_in_enum_order() {
  for (std::size_t i = 0; i < std::size(kAlgorithms); ++i) {
    if (static_cast<std::size_t>(kAlgorithms[i].algorithm) != i) return false;
    if (kAlgorithms[i].make == nullptr) return false;
  }
  return true;
}
static_assert(rows_in_enum_order(), "kAlgorithms: one row per Algorithm enumerator, in order");

}  // namespace

std::span<const AlgorithmInfo> registered_algorithms() {
  return kAlgorithms;
}

const AlgorithmInfo& algorithm_info(Algorithm algorithm) {
  const auto i = static_cast<std::size_t>(algorithm);
  if (i >= std::size(kAlgorithms)) throw std::invalid_argument("algorithm: invalid enumerator");
  return kAlgorithms[i];
}

std::string algorithm_names(std::string_view separator) {
  std::string list;
  for (const AlgorithmInfo& a : kAlgorithms) {
    if (!list.empty()) list += separator;
    list += a.name;
  }
  return list;
}

std::string to_string(Algorithm algorithm) {
  const auto i = static_cast<std::size_t>(algorithm);
  return i < std::size(kAlgorithms) ? std::string(kAlgorithms[i].name) : "?";
}

std::optional<Algorithm> parse_algorithm(const std::string& name) {
  for (const AlgorithmInfo& a : kAlgorithms) {
    if (a.name == name) return a.algorithm;
  }
  return std::nullopt;
}

void check_population(const GlobalOptions& options, std::string_view caller) {
  const AlgorithmInfo& info = algorithm_info(options.algorithm);
  if (options.population < info.min_population) {
    throw std::invalid_argument(std::string(caller) + ": " + std::string(info.name) +
                                " needs a population of at least " +
                                std::to_string(info.min_population));
  }
}

void SolveGlobal(const GlobalOptions& options, const pagmo::problem& problem,
                 GlobalSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("SolveGlobal: null summary");
  *summary = {};
  check_population(options, "SolveGlobal");
  const AlgorithmInfo& info = algorithm_info(options.algorithm);
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  const pagmo::bfe bfe{ParallelBfe{options.threads}};
  // Copies of a TuningProblem share its evaluation cache, so the count seen through `problem`
  // includes the population's copy.
  const TuningProblem* tuning = problem.extract<TuningProblem>();
  const std::uint64_t repeats0 = tuning != nullptr ? tuning->repeats() : 0;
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

  AlgorithmContext context;
  context.bfe = &bfe;
  context.report = [&](unsigned iteration, unsigned long long fevals, double best_cost) {
    HistoryPoint h;
    h.iteration = iteration;
    h.fevals = fevals;
    h.best_cost = best_cost;
    h.wall_seconds = elapsed();
    summary->history.push_back(h);
    if (options.progress) options.progress(h);
  };
  pagmo::algorithm algo = info.make(options, context);
  record(0);
  if (info.whole_run) {  // every generation in one evolve(), reported through the context
    pop = algo.evolve(pop);
    summary->interrupted = summary->history.back().iteration < options.generations;
  } else {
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
  summary->repeats = tuning != nullptr ? tuning->repeats() - repeats0 : 0;
  summary->wall_seconds = elapsed();
}

}  // namespace fopid::tuner
