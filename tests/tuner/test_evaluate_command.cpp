// `fopid evaluate` (fopid/tuner/evaluate.hpp): the tuner's J of a CSV of candidates. Its costs
// are the TuningProblem's to the bit for any thread count and batch width, rows keep their input
// lines, and bad input is refused by file, line and gain with exit 2 and nothing written.
#include <gtest/gtest.h>

#include <charconv>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "../common/cli_run.hpp"
#include "../common/scratch_dir.hpp"
#include "fopid/cli.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/evaluate.hpp"
#include "fopid/tuner/problem.hpp"
#include "rdyn/io.hpp"

namespace fs = std::filesystem;
using namespace fopid;
using namespace fopid::tuner;

namespace {

using fopid_test::CliRun;

CliRun evaluate_cli(std::vector<std::string> args) {
  return fopid_test::run_cli(run_evaluate, "evaluate", std::move(args));
}

std::string quick_path() {
  return (fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml").string();
}

fs::path fresh_dir(const std::string& name) {
  return fopid_test::scratch_dir(name);
}

std::shared_ptr<const Scenario> quick() {
  LoadOptions load;
  load.models_dir = FOPID_MODELS_DIR;
  return std::make_shared<const Scenario>(load_scenario(quick_path(), load));
}

// The rows of an evaluation.csv after its header, split at commas.
std::vector<std::vector<std::string>> rows_of(const fs::path& file) {
  std::istringstream in(rdyn::read_file(file));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "line,kp,ki,kd,lambda,mu,cost,itae,penalty,excess,diverged");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream f(line);
    for (std::string v; std::getline(f, v, ',');) fields.push_back(v);
    rows.push_back(fields);
  }
  return rows;
}

double number(const std::string& text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  EXPECT_TRUE(ec == std::errc() && end == text.data() + text.size()) << text;
  return v;
}

const char* const kCandidates =
    "# five candidates of tune_quick\n"
    "kp,ki,kd,lambda,mu\n"
    "30, 10, 8, 0.9, 0.8\n"
    "\n"
    "120,40,20,0.5,1.2\n"
    "5,0,1,0.2,0.3\n"
    "# a comment between rows\n"
    "60,60,60,1,1\n"
    "250,5,2,0.05,0.05\n";

}  // namespace

TEST(EvaluateCommand, CostsAreTheTuningProblemsForAnyThreadsAndBatch) {
  const fs::path dir = fresh_dir("evaluate_costs");
  rdyn::write_file_atomically(dir / "c.csv", kCandidates);
  const TuningProblem problem(quick(), {});
  std::string first;
  for (const std::vector<std::string>& options :
       {std::vector<std::string>{"--threads", "2"}, {"--threads", "1", "--batch", "1"}}) {
    std::vector<std::string> args = {quick_path(), (dir / "c.csv").string(), "--out",
                                     (dir / "e.csv").string()};
    args.insert(args.end(), options.begin(), options.end());
    const CliRun r = evaluate_cli(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("evaluated 5 candidates"), std::string::npos) << r.out;
    const auto rows = rows_of(dir / "e.csv");
    ASSERT_EQ(rows.size(), 5u);
    const std::vector<std::string> lines = {"3", "5", "6", "8", "9"};
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), 11u);
      EXPECT_EQ(rows[i][0], lines[i]);
      pagmo::vector_double x;
      for (std::size_t k = 1; k <= 5; ++k) x.push_back(number(rows[i][k]));
      const Evaluation e = problem.evaluate(x);
      EXPECT_EQ(number(rows[i][6]), e.cost) << "line " << lines[i];
      EXPECT_EQ(number(rows[i][7]), e.itae);
      EXPECT_EQ(number(rows[i][8]), e.penalty);
      EXPECT_EQ(number(rows[i][9]), e.excess);
      EXPECT_EQ(rows[i][10], e.diverged ? "1" : "0");
    }
    const std::string text = rdyn::read_file(dir / "e.csv");
    if (first.empty()) first = text;
    EXPECT_EQ(text, first);  // the same file for every thread count and batch width
  }
  fs::remove_all(dir);
}

TEST(EvaluateCommand, IopidRowsAndThePenaltyChoice) {
  const fs::path dir = fresh_dir("evaluate_iopid");
  rdyn::write_file_atomically(dir / "pid.csv", "kp,ki,kd\n30,10,8\n120,40,20\n");
  const CliRun r = evaluate_cli({quick_path(), (dir / "pid.csv").string(), "--iopid", "--penalty",
                                 "none", "--out", (dir / "e.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = rows_of(dir / "e.csv");
  ASSERT_EQ(rows.size(), 2u);
  ProblemOptions options;
  options.penalty = Penalty::kNone;
  const TuningProblem full(quick(), options);  // (kp, ki, kd, 1, 1) on the FOPID's problem
  for (const auto& row : rows) {
    EXPECT_EQ(row[4], "1");
    EXPECT_EQ(row[5], "1");
    const Evaluation e = full.evaluate({number(row[1]), number(row[2]), number(row[3]), 1.0, 1.0});
    EXPECT_EQ(number(row[6]), e.cost);
    EXPECT_EQ(number(row[6]), number(row[7]));  // no penalty: J = ITAE
  }
  fs::remove_all(dir);
}

TEST(EvaluateCommand, BadInputIsNamedAndNothingIsWritten) {
  const fs::path dir = fresh_dir("evaluate_bad");
  const std::string file = (dir / "c.csv").string();
  const std::string out = (dir / "e.csv").string();
  struct Case {
    std::string content, message;
  };
  const std::vector<Case> cases = {
      {"kp,ki,kd,mu,lambda\n1,2,3,0.5,0.5\n",
       file + ":1: expected the header kp,ki,kd,lambda,mu, got 'kp,ki,kd,mu,lambda'"},
      {"kp,ki,kd,lambda,mu\n1,2,3,0.5\n",
       file + ":2: expected 5 values (kp,ki,kd,lambda,mu), got 4"},
      {"kp,ki,kd,lambda,mu\n1,2,3,0.5,0.5\n1,2x,3,0.5,0.5\n",
       file + ":3: ki: '2x' is not a number"},
      {"kp,ki,kd,lambda,mu\n1,2,,0.5,0.5\n", file + ":2: kd: '' is not a number"},
      {"kp,ki,kd,lambda,mu\n-1,2,3,0.5,0.5\n", file + ":2: kp: must be >= 0, got -1"},
      {"kp,ki,kd,lambda,mu\n\n1,2,3,4,0.5\n", file + ":3: lambda: must be in (0, 1]"},
      {"kp,ki,kd,lambda,mu\n1,2,3,nan,0.5\n", file + ":2: lambda:"},
      {"", file + ": empty; expected the header kp,ki,kd,lambda,mu"},
      {"# only a comment\nkp,ki,kd,lambda,mu\n", file + ": no candidates after the header"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.content);
    rdyn::write_file_atomically(file, c.content);
    const CliRun r = evaluate_cli({quick_path(), file, "--out", out});
    EXPECT_EQ(r.code, kExitUsage);
    EXPECT_EQ(r.err.rfind("error: " + c.message, 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  const CliRun missing = evaluate_cli({quick_path(), (dir / "none.csv").string(), "--out", out});
  EXPECT_EQ(missing.code, kExitUsage);
  EXPECT_NE(missing.err.find((dir / "none.csv").string()), std::string::npos) << missing.err;
  rdyn::write_file_atomically(file, "kp,ki,kd,lambda,mu\n1,2,3,0.5,0.5\n");
  const CliRun batch = evaluate_cli({quick_path(), file, "--batch", "3", "--out", out});
  EXPECT_EQ(batch.code, kExitUsage);
  EXPECT_NE(batch.err.find("must be one of 0, 1"), std::string::npos) << batch.err;
  EXPECT_FALSE(fs::exists(out));
  // CLI11's PositiveNumber refuses inf but lets nan through: check_penalty_weight refuses it.
  const CliRun w = evaluate_cli({quick_path(), file, "--penalty-weight", "nan", "--out", out});
  EXPECT_EQ(w.code, kExitUsage);
  EXPECT_EQ(w.err, "error: --penalty-weight: must be a finite number > 0\n");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}
