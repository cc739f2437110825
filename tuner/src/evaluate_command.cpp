// See fopid/tuner/evaluate.hpp.
#include "fopid/tuner/evaluate.hpp"

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fopid/json.hpp"
#include "fopid/number_table.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/executor.hpp"
#include "fopid/tuner/mpi.hpp"
#include "fopid/tuner/tune.hpp"
#include "mpi_launch.hpp"
#include "rdyn/io.hpp"

namespace fopid::tuner {

std::vector<pagmo::vector_double> read_candidates_csv(const std::filesystem::path& path, bool iopid,
                                                      int dof, std::vector<int>* lines) {
  std::string text;
  try {
    text = rdyn::read_file(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(e.what());  // bad input (exit 2): it names the file
  }
  const std::vector<std::string> columns =
      iopid ? std::vector<std::string>{"kp", "ki", "kd"}
            : std::vector<std::string>{"kp", "ki", "kd", "lambda", "mu"};
  const std::string where = path.string();
  std::vector<pagmo::vector_double> xs;
  if (lines != nullptr) lines->clear();
  for (NumberRow& row : parse_number_table(text, where, columns)) {
    try {
      check_candidate(row.values, iopid, dof);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ":" + std::to_string(row.line) + ": " + e.what());
    }
    xs.push_back(std::move(row.values));
    if (lines != nullptr) lines->push_back(row.line);
  }
  if (xs.empty()) throw std::invalid_argument(where + ": no candidates after the header");
  return xs;
}

std::string evaluation_csv(const std::vector<pagmo::vector_double>& xs,
                           const std::vector<int>& lines,
                           const std::vector<Evaluation>& evaluations, bool iopid) {
  if (xs.size() != evaluations.size() || lines.size() != xs.size()) {
    throw std::invalid_argument("evaluation_csv: candidates, lines and evaluations differ in size");
  }
  std::string csv = "line,kp,ki,kd,lambda,mu,cost,itae,penalty,excess,diverged\n";
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const pagmo::vector_double& x = xs[i];
    const Evaluation& e = evaluations[i];
    csv.append(std::to_string(lines[i]));
    for (std::size_t k = 0; k < 5; ++k) {
      const bool given = k < x.size() && !(iopid && k >= 3);  // the IOPID's λ = μ = 1
      csv.append(",").append(json::shortest(given ? x[k] : 1.0));
    }
    for (double v : {e.cost, e.itae, e.penalty, e.excess})
      csv.append(",").append(json::shortest(v));
    csv.append(e.diverged ? ",1\n" : ",0\n");
  }
  return csv;
}

namespace {

// What `fopid evaluate` parses into.
struct EvaluateCommand {
  std::filesystem::path scenario_path, candidates_path;
  std::filesystem::path out_path = "evaluation.csv";
  std::string penalty = "excess";
  ProblemOptions problem;
  int threads = 0;
  JitMode jit = JitMode::automatic;
};

int run_evaluate_command(EvaluateCommand command, const std::string& command_line,
                         std::ostream& out_all, std::ostream& err_all) {
  // Under mpirun (and only then: a singleton MPI_Init costs ~0.9 s, mpi.hpp) the candidates are
  // shared out over the ranks, as `fopid tune` shares its evaluations; only rank 0 prints
  // (errors: every rank) and writes the file.
  std::optional<MpiSession> session;
  std::shared_ptr<const MpiExecutor> mpi;
  if (MpiSession::launched_by_mpirun()) {
    try {
      session.emplace();
      mpi = std::make_shared<const MpiExecutor>(command.threads);
    } catch (...) {
      return report_exception(err_all);
    }
  }
  detail::RankStreams streams(mpi.get(), out_all, err_all);
  const bool root = streams.root();
  std::ostream& out = streams.out();
  std::ostream& err = streams.err();
  ProblemOptions& options = command.problem;
  std::shared_ptr<const Scenario> scenario;
  std::vector<int> lines;
  std::vector<pagmo::vector_double> xs;
  int start_code = kExitOk;
  try {
    options.penalty = *parse_penalty(command.penalty);  // checked by IsMember
    check_penalty_weight(options.penalty_weight);
    // Where the CSV goes, before the simulations: a file in a writable folder. Only the rank
    // that writes it looks (under MPI the others may not see that file system).
    if (root) {
      if (command.out_path.empty()) throw std::runtime_error("--out: an empty path is no file");
      if (std::error_code ec; std::filesystem::is_directory(command.out_path, ec)) {
        throw std::runtime_error("--out '" + command.out_path.string() +
                                 "': is a folder, not a file");
      }
      rdyn::check_output_folder(command.out_path.has_parent_path() ? command.out_path.parent_path()
                                                                   : std::filesystem::path("."),
                                "--out");
    }
    LoadOptions load;
    load.dynamics.jit = command.jit;
    load.dynamics.notes = root ? &err : nullptr;
    scenario = std::make_shared<const Scenario>(load_scenario(command.scenario_path, load));
    xs = read_candidates_csv(command.candidates_path, options.iopid, scenario->dof(), &lines);
  } catch (...) {
    start_code = report_exception(err);
  }
  if (mpi) {
    start_code = detail::start_on_ranks(*mpi, start_code, command_line,
                                        {command.scenario_path, command.candidates_path},
                                        scenario.get(), options, err);
  }
  if (start_code != kExitOk) return start_code;
  try {
    if (mpi) {
      options.executor = mpi;
    } else {
      options.executor = std::make_shared<const ThreadExecutor>(command.threads);
    }
    std::vector<Evaluation> evaluations;
    const auto start = std::chrono::steady_clock::now();
    {
      const TuningProblem problem(scenario, options);
      evaluations = problem.evaluate_batch(xs);
    }
    options.executor.reset();  // before MPI_Finalize, the session's end
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!root) return kExitOk;
    rdyn::write_file_atomically(command.out_path,
                                evaluation_csv(xs, lines, evaluations, options.iopid));
    std::size_t best = 0, diverged = 0;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      if (evaluations[i].cost < evaluations[best].cost) best = i;
      diverged += evaluations[i].diverged ? 1 : 0;
    }
    out << "evaluated " << xs.size() << " candidates in " << seconds << " s (" << diverged
        << " diverged); lowest J " << json::shortest(evaluations[best].cost) << " (ITAE "
        << json::shortest(evaluations[best].itae) << ") on line " << lines[best] << "\n"
        << "wrote " << command.out_path.string() << "\n";
    return kExitOk;
  } catch (...) {
    options.executor.reset();
    return report_exception(err);
  }
}

}  // namespace

void add_evaluate_command(CLI::App& parent, CommandContext& context) {
  const auto c = std::make_shared<EvaluateCommand>();
  CLI::App* app = parent.add_subcommand(
      "evaluate", "the tuner's J of many candidates (a CSV of gains) -> evaluation.csv");
  app->add_option("scenario", c->scenario_path, "scenario YAML")->required();
  app->add_option("candidates", c->candidates_path,
                  "CSV: header kp,ki,kd,lambda,mu (kp,ki,kd with --iopid), one candidate per line")
      ->required();
  app->add_flag("--iopid", c->problem.iopid, "integer-order PID: λ = μ = 1, rows kp,ki,kd");
  app->add_option("--penalty", c->penalty, "torque penalty: excess (default), time, death, none")
      ->check(CLI::IsMember({"excess", "time", "death", "none"}));
  app->add_option("--penalty-weight", c->problem.penalty_weight,
                  "weight w of the torque penalty (default 10)");  // check_penalty_weight
  app->add_option("--threads", c->threads, "threads, 0 = all cores (default)")
      ->check(thread_count_check());
  app->add_option("--batch", c->problem.batch_lanes,
                  "candidates per batched simulation: 1 = scalar, 2/4/8 = SSE2/AVX2/AVX-512 "
                  "lanes, 0 = the widest the CPU supports (default)")
      ->check(batch_width_check());
  app->add_option("--out", c->out_path, "output CSV (default: evaluation.csv)");
  add_jit_options(*app, c->jit);
  app->callback([c, &context] {
    context.code = run_evaluate_command(*c, context.command_line, *context.out, *context.err);
  });
}

int run_evaluate(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return run_subcommand(&add_evaluate_command, argc, argv, out, err);
}

}  // namespace fopid::tuner
