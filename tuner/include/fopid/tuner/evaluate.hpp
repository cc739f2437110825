// `fopid evaluate`: the tuner's objective J (eq. (22) plus the torque penalty of eq. (23), what
// `fopid tune` minimises) of many candidate gain sets at once, batched on SIMD lanes and spread
// over threads as a tuning run's evaluations are (TuningProblem::evaluate_batch). For sweeps and
// landscapes of J from the command line; Python has fopid.evaluate, C++ the TuningProblem.
//
//   fopid evaluate SCENARIO.yaml CANDIDATES.csv [--iopid] [--penalty excess|time|death|none]
//                  [--penalty-weight W] [--threads N] [--batch W] [--out FILE]
//   CANDIDATES.csv: the header `kp,ki,kd,lambda,mu` (`kp,ki,kd` with --iopid: λ = μ = 1), then
//   one candidate per line, the same gains for every joint; blank lines and lines starting with
//   '#' are skipped. Writes FILE (default evaluation.csv) atomically, one row per candidate in
//   the input's order:
//     line,kp,ki,kd,lambda,mu,cost,itae,penalty,excess,diverged
//   (line: the candidate's line in CANDIDATES.csv; doubles as the shortest text that reads back
//   to the same bits; diverged 0 or 1), and prints the count, the time and the best candidate.
//   Every candidate is checked before anything is simulated: a bad one exits 2 with
//   `CANDIDATES.csv:LINE: lambda: ...` and nothing is written. Exit codes as fopid/cli.hpp.
//   J does not depend on --threads or --batch (a lane's result is the scalar run's).
//
// Usage (library)
//   std::vector<int> lines;
//   auto xs = fopid::tuner::read_candidates_csv(path, /*iopid=*/false, scenario->dof(), &lines);
//   auto evaluations = fopid::tuner::TuningProblem(scenario, {}).evaluate_batch(xs);
//   rdyn::write_file_atomically(out, fopid::tuner::evaluation_csv(xs, lines, evaluations, false));
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <pagmo/types.hpp>

#include "fopid/cli.hpp"
#include "fopid/tuner/problem.hpp"

namespace fopid::tuner {

// The candidates of a CSV file as above, each checked by check_candidate; `lines` (if not null)
// receives each candidate's 1-based line number. Throws std::invalid_argument
// "PATH:LINE: reason" (a header that is not the expected one, a wrong count of values, a value
// that is not a number: parse_number_table, fopid/number_table.hpp; a gain check_candidate
// refuses), "PATH: empty; ...", "PATH: no candidates after the header", or rdyn::read_file's
// message naming PATH for a file that cannot be read.
std::vector<pagmo::vector_double> read_candidates_csv(const std::filesystem::path& path, bool iopid,
                                                      int dof, std::vector<int>* lines = nullptr);

// The output file's text (see above): one row per candidate, xs[i] with lines[i].
std::string evaluation_csv(const std::vector<pagmo::vector_double>& xs,
                           const std::vector<int>& lines,
                           const std::vector<Evaluation>& evaluations, bool iopid);

// Registers `evaluate` on `app`; `context` must outlive the app's parse.
void add_evaluate_command(CLI::App& app, CommandContext& context);

// `fopid evaluate ...` alone (argv[0] is "evaluate"): an app with just that subcommand (tests).
int run_evaluate(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fopid::tuner
