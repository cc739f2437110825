// `fopid paper --quick` end to end: it exits 0, writes every file and figure the report refers
// to, the report's tables agree with results.json, nothing is NaN, applied torques respect the
// limits, every claim has a verdict; bad input exits 2 and writes nothing; SIGINT still writes
// complete results, SIGKILL leaves the previous complete files in place.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "../common/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kFopid = fs::path(FOPID_BIN_DIR) / "fopid";
const fs::path kScenario = fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child `fopid paper ...` whose stdout is read line by line; `until` (if not empty) sends
// `signal` once a line containing it appears. Returns the exit status as waitpid reports it.
struct ChildRun {
  int status = -1;
  std::string output;
};

ChildRun run_fopid(const std::vector<std::string>& args, const std::string& until = "",
                   int signal = 0) {
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fd[1], STDOUT_FILENO);
    ::close(pipe_fd[0]);
    ::close(pipe_fd[1]);
    std::vector<char*> argv{const_cast<char*>(kFopid.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(kFopid.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(pipe_fd[1]);
  ChildRun run;
  bool sent = false;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buffer, sizeof buffer)) > 0;) {
    run.output.append(buffer, static_cast<std::size_t>(n));
    if (!sent && !until.empty() && run.output.find(until) != std::string::npos) {
      ::kill(pid, signal);
      sent = true;
    }
  }
  ::close(pipe_fd[0]);
  ::waitpid(pid, &run.status, 0);
  return run;
}

int exit_code(const ChildRun& r) {
  return WIFEXITED(r.status) ? WEXITSTATUS(r.status) : -1;
}

// A path that does not exist yet, in a fresh scratch folder.
fs::path fresh_dir(const std::string& name) {
  return fopid_test::scratch_dir("paper_test_" + name) / "out";
}

// Every scalar of a YAML/JSON tree, with its path.
void scalars(const YAML::Node& n, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (n.IsScalar()) {
    out.emplace_back(path, n.Scalar());
  } else if (n.IsNull()) {
    out.emplace_back(path, "null");
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      scalars(n[i], path + "[" + std::to_string(i) + "]", out);
  } else if (n.IsMap()) {
    for (const auto& kv : n) scalars(kv.second, path + "." + kv.first.as<std::string>(), out);
  }
}

std::string sig(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

class PaperQuick : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fresh_dir("quick");
    run_ =
        run_fopid({"paper", "--quick", "--scenario", kScenario.string(), "--out", dir_->string()});
  }
  static void TearDownTestSuite() { fs::remove_all(*dir_); }
  static YAML::Node results() { return YAML::LoadFile((*dir_ / "results.json").string()); }
  static inline std::optional<fs::path> dir_;
  static inline std::optional<ChildRun> run_;
};

TEST_F(PaperQuick, ExitsZeroWithProgressAndEveryFile) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  for (const char* stage : {"[1/8]", "[2/8]", "[3/8]", "[4/8]", "[5/8]", "[6/8]", "[7/8]", "[8/8]"})
    EXPECT_NE(run_->output.find(stage), std::string::npos) << stage << "\n" << run_->output;
  for (const char* f :
       {"report.md", "results.json", "data/feasibility.csv", "data/nominal.csv", "data/impulse.csv",
        "data/noise.csv", "data/metrics.csv", "data/optimiser_runs.csv",
        "data/optimiser_summary.csv", "data/robustness.csv", "data/tuning_history.csv",
        "tuning/paper-fopid/result.json", "tuning/paper-iopid/result.json",
        "scenarios/nominal.yaml"})
    EXPECT_TRUE(fs::is_regular_file(*dir_ / f)) << f;
}

TEST_F(PaperQuick, EveryFigureTheReportNamesExistsAsPngAndSvg) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const std::string report = read(*dir_ / "report.md");
  const std::regex link(R"(\]\(figures/([A-Za-z0-9_+\-]+)\.png\))");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(report.begin(), report.end(), link);
       it != std::sregex_iterator(); ++it)
    names.insert((*it)[1]);
  EXPECT_GE(names.size(), 10u);  // Figs. 5–12, feasibility, robustness
  for (const std::string& n : names) {
    const std::string png = read(*dir_ / "figures" / (n + ".png"));
    ASSERT_GE(png.size(), 8u) << n;
    EXPECT_EQ(png.substr(1, 3), "PNG") << n;
    EXPECT_NE(read(*dir_ / "figures" / (n + ".svg")).find("<svg"), std::string::npos) << n;
  }
  for (const auto& e : fs::directory_iterator(*dir_ / "figures"))  // no temporary leftovers
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(PaperQuick, ResultsHaveNoNonFiniteNumbers) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  std::vector<std::pair<std::string, std::string>> all;
  scalars(results(), "", all);
  EXPECT_GT(all.size(), 200u);
  for (const auto& [path, value] : all) {
    EXPECT_NE(value, "null") << path;  // NaN and ±inf are written as null
    EXPECT_EQ(value.find("nan"), std::string::npos) << path;
  }
  const std::string report = read(*dir_ / "report.md");
  EXPECT_EQ(report.find("NaN"), std::string::npos);
  EXPECT_EQ(report.find("| |"), std::string::npos);  // no empty table cell
}

TEST_F(PaperQuick, AppliedTorqueNeverExceedsTheLimits) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const YAML::Node tracks = results()["tracks"];
  ASSERT_TRUE(tracks["paper"]);
  int checked = 0;
  for (const auto& track : tracks) {
    for (const auto& variant : track.second["cases"]) {
      for (const auto& gains : variant.second) {
        const auto peak = gains.second["peak_torque_applied"].as<std::vector<double>>();
        const auto limit = gains.second["torque_limit"].as<std::vector<double>>();
        ASSERT_EQ(peak.size(), limit.size());
        for (std::size_t j = 0; j < peak.size(); ++j) {
          // Exactly: the applied torque is the command clamped to the limit (measured: equal).
          EXPECT_LE(peak[j], limit[j]) << track.first << " joint " << j + 1;
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(checked, 2 * 3 * 3 * 6);  // both tasks (the paper's is infeasible), 3 × 3 cases
}

TEST_F(PaperQuick, EveryClaimHasAVerdictAndAppearsInTheReport) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const std::string report = read(*dir_ / "report.md");
  const std::set<std::string> verdicts{"holds", "partly", "does not hold", "not tested"};
  int claims = 0;
  for (const auto& track : results()["tracks"]) {
    for (const auto& c : track.second["claims"]) {
      const std::string verdict = c["verdict"].as<std::string>();
      EXPECT_TRUE(verdicts.count(verdict)) << verdict;
      EXPECT_FALSE(c["measured"].as<std::string>().empty());
      const std::string row = c["claim"].as<std::string>();
      EXPECT_NE(report.find(row), std::string::npos) << row;
      ++claims;
    }
  }
  EXPECT_GE(claims, 12 + 10);  // the paper's task (with Fig. 12) and the feasible one
}

TEST_F(PaperQuick, ReportTablesMatchTheJson) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const std::string report = read(*dir_ / "report.md");
  const YAML::Node paper = results()["tracks"]["paper"];
  const YAML::Node g = paper["tuning"]["fopid"]["gains"];
  const std::string gains_row =
      "| FOPID (tuned) | " + sig(g["kp"].as<double>(), 5) + " | " + sig(g["ki"].as<double>(), 5) +
      " | " + sig(g["kd"].as<double>(), 5) + " | " + sig(g["lambda"].as<double>(), 4) + " | " +
      sig(g["mu"].as<double>(), 4) + " | ";
  EXPECT_NE(report.find(gains_row), std::string::npos) << gains_row;
  for (const char* key : {"fopid", "iopid", "table2"}) {
    const double itae = paper["cases"]["nominal"][key]["itae"].as<double>();
    EXPECT_NE(report.find(" | " + sig(itae, 5) + " | "), std::string::npos) << key;
  }
  // The data behind the figures: a rectangular CSV with the run's samples.
  std::istringstream csv(read(*dir_ / "data/nominal.csv"));
  std::string line;
  std::getline(csv, line);
  const auto columns = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns);
    ++rows;
  }
  EXPECT_GE(rows, 1000);  // 10 s every 5 ms
}

// Multi-start, penalty-weight sensitivity, the other velocity measurement: each in
// results.json and consistent with the rest.
TEST_F(PaperQuick, MultiStartSensitivityAndBothVelocityMeasurements) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const YAML::Node r = results();
  const unsigned restarts = r["budget"]["restarts"].as<unsigned>();
  EXPECT_EQ(restarts, 2u);  // --quick
  for (const auto& track : r["tracks"]) {
    for (const char* key : {"fopid", "iopid"}) {
      const YAML::Node t = track.second["tuning"][key];
      ASSERT_EQ(t["restarts"].size(), restarts) << track.first << " " << key;
      std::vector<double> j;
      for (const auto& run : t["restarts"]) j.push_back(run["cost"].as<double>());
      std::sort(j.begin(), j.end());
      // The kept result is the best seed's, exactly (the spread's best is the tuning's J).
      EXPECT_EQ(t["spread"]["best"].as<double>(), j.front()) << track.first << " " << key;
      EXPECT_EQ(t["spread"]["worst"].as<double>(), j.back());
      EXPECT_EQ(t["cost"].as<double>(), j.front()) << track.first << " " << key;
    }
    const YAML::Node other = track.second["noise_response_other_velocity"];
    ASSERT_TRUE(other) << track.first;
    EXPECT_EQ(other["fopid"]["joints"][0].as<int>(), 1);
    EXPECT_GT(other["fopid"]["rms_deviation"][0].as<double>(), 0.0);
    EXPECT_TRUE(
        fs::is_regular_file(*dir_ / "scenarios" / (other["variant"].as<std::string>() + ".yaml")));
  }
  const YAML::Node sens = r["penalty_sensitivity"];
  ASSERT_EQ(sens.size(), 3u);
  const double weights[] = {1.0, 10.0, 100.0};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(sens[k]["penalty_weight"].as<double>(), weights[k]);
    // J = ITAE + w · excess, the same sum (measured: equal bits; 4 ulps allowed).
    const double j = sens[k]["itae"].as<double>() + weights[k] * sens[k]["excess"].as<double>();
    EXPECT_DOUBLE_EQ(sens[k]["cost"].as<double>(), j) << k;
  }
  const std::string report = read(*dir_ / "report.md");
  EXPECT_NE(report.find("Penalty-weight sensitivity"), std::string::npos);
  EXPECT_NE(report.find("Multi-start: each controller tuned from 2 seeds"), std::string::npos);
}

// The robust-tuned FOPID beside the nominal-tuned one: its report section and JSON agree, its
// worst J is the max of its plants' J (exactly: the aggregate is a max), its objective's plants
// are the robustness variants' own mismatch nodes, and the robustness stage ran its gains on
// every variant.
TEST_F(PaperQuick, RobustTuningBesideTheNominalTuning) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  EXPECT_NE(run_->output.find("robust tuning"), std::string::npos) << run_->output;
  const YAML::Node r = results();
  const YAML::Node rt = r["robust_tuning"];
  ASSERT_TRUE(rt["tuned"].as<bool>());
  EXPECT_EQ(rt["aggregate"].as<std::string>(), "worst");
  const auto names = rt["variants"].as<std::vector<std::string>>();
  ASSERT_EQ(names, (std::vector<std::string>{"nominal", "payload", "mass+20", "mass-20"}));
  EXPECT_EQ(r["budget"]["robust_population"].as<unsigned>(), 4u);  // --quick
  EXPECT_EQ(r["budget"]["robust_generations"].as<unsigned>(), 2u);
  EXPECT_EQ(r["budget"]["robust_refine_evaluations"].as<int>(), 16);
  EXPECT_EQ(rt["global_fevals"].as<unsigned>(), 4u * (2u + 1u));
  EXPECT_GT(rt["refine_simulations"].as<int>(), 12);  // the start and a BOBYQA round
  EXPECT_LE(rt["refine_simulations"].as<int>(), 16);
  EXPECT_GT(rt["wall_seconds"].as<double>(), 0.0);
  EXPECT_GT(rt["cpu_seconds"].as<double>(), 0.0);

  const std::string report = read(*dir_ / "report.md");
  EXPECT_NE(report.find("### Robust tuning (beyond the paper)"), std::string::npos);
  EXPECT_NE(report.find("| FOPID (robust-tuned) |"), std::string::npos);  // the column header
  const YAML::Node g = rt["gains"];
  const std::string gains_row =
      "| FOPID (robust-tuned) | " + sig(g["kp"].as<double>(), 5) + " | " +
      sig(g["ki"].as<double>(), 5) + " | " + sig(g["kd"].as<double>(), 5) + " | " +
      sig(g["lambda"].as<double>(), 4) + " | " + sig(g["mu"].as<double>(), 4) + " | " +
      sig(rt["cost"].as<double>(), 5) + " |";
  EXPECT_NE(report.find(gains_row), std::string::npos) << gains_row;

  const YAML::Node per = rt["per_variant"];
  ASSERT_EQ(per.size(), names.size());
  double worst = -1.0, worst_nominal_tuned = -1.0;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const YAML::Node v = per[k], n = per[k]["nominal_tuned"];
    EXPECT_EQ(v["name"].as<std::string>(), names[k]);
    const std::string row = "| " + names[k] + " | " + sig(n["cost"].as<double>(), 5) + " | " +
                            sig(v["cost"].as<double>(), 5) + " | " +
                            sig(n["itae"].as<double>(), 5) + " | " +
                            sig(v["itae"].as<double>(), 5) + " | ";
    EXPECT_NE(report.find(row), std::string::npos) << row;
    worst = std::max(worst, v["cost"].as<double>());
    worst_nominal_tuned = std::max(worst_nominal_tuned, n["cost"].as<double>());
  }
  EXPECT_EQ(rt["cost"].as<double>(), worst);
  EXPECT_EQ(rt["nominal_tuned_cost"].as<double>(), worst_nominal_tuned);
  // The tuner's own result.json: the same aggregate.
  const YAML::Node tuned = YAML::LoadFile((*dir_ / "tuning/robust-fopid/result.json").string());
  EXPECT_EQ(tuned["best"]["evaluation"]["cost"].as<double>(), rt["cost"].as<double>());
  EXPECT_EQ(tuned["robust"]["value"].as<double>(), rt["cost"].as<double>());

  // The objective's plants are the robustness variants' mismatch nodes, value for value.
  const YAML::Node robust_yaml =
      YAML::LoadFile((*dir_ / rt["scenario"].as<std::string>()).string());
  const YAML::Node listed = robust_yaml["robust"]["variants"];
  ASSERT_EQ(listed.size(), names.size());
  EXPECT_FALSE(listed[0]["mismatch"]);
  for (std::size_t k = 1; k < names.size(); ++k) {
    const YAML::Node own = YAML::LoadFile((*dir_ / "scenarios" / (names[k] + ".yaml")).string());
    std::vector<std::pair<std::string, std::string>> a, b;
    scalars(listed[k]["mismatch"], "", a);
    scalars(own["mismatch"], "", b);
    EXPECT_FALSE(a.empty()) << names[k];
    EXPECT_EQ(a, b) << names[k];
  }

  // Every robustness row has the robust-tuned gains beside the three sets, in the report too.
  const YAML::Node rows = r["robustness"];
  ASSERT_GE(rows.size(), 6u);  // payload, mass ±20, three operator methods
  for (const auto& row : rows) {
    for (const char* key : {"fopid", "iopid", "table2", "fopid_robust"})
      ASSERT_TRUE(row.second[key]) << row.first << " " << key;
    const YAML::Node m = row.second["fopid_robust"];
    const std::string cell =
        m["diverged"].as<bool>() ? std::string("diverged") : sig(m["itae"].as<double>(), 4) + " / ";
    EXPECT_NE(report.find(cell), std::string::npos) << row.first << " " << cell;
  }
  // The tuner's per-plant ITAE and the robustness stage's run of the same gains on the same
  // plant are one simulation each of the same scenario (measured: equal bits), for both FOPIDs.
  const YAML::Node nominal_case = r["tracks"][rt["task"].as<std::string>()]["cases"]["nominal"];
  for (std::size_t k = 0; k < names.size(); ++k) {
    const bool nominal = k == 0;
    EXPECT_DOUBLE_EQ(nominal ? rt["nominal_run"]["itae"].as<double>()
                             : rows[names[k]]["fopid_robust"]["itae"].as<double>(),
                     per[k]["itae"].as<double>())
        << names[k];
    EXPECT_DOUBLE_EQ(nominal ? nominal_case["fopid"]["itae"].as<double>()
                             : rows[names[k]]["fopid"]["itae"].as<double>(),
                     per[k]["nominal_tuned"]["itae"].as<double>())
        << names[k];
  }
  // The sentence is built from the table: its worst J figures are the two aggregates.
  const std::string sentence = "Measured (the table above): over these 4 plants the worst J is " +
                               sig(worst_nominal_tuned, 5) + " (";
  EXPECT_NE(report.find(sentence), std::string::npos) << sentence;
  EXPECT_NE(report.find(") robust-tuned, "), std::string::npos);
}

TEST(PaperCommand, BadScenarioExitsTwoAndWritesNothing) {
  const fs::path dir = fresh_dir("bad");
  const fs::path bad = fs::path(FOPID_TEST_DATA_DIR) / "bad_scenarios";
  ASSERT_TRUE(fs::is_directory(bad));
  const fs::path first = *fs::directory_iterator(bad);
  const ChildRun r =
      run_fopid({"paper", "--quick", "--scenario", first.string(), "--out", dir.string()});
  EXPECT_EQ(exit_code(r), 2) << first;
  EXPECT_FALSE(fs::exists(dir));
  const ChildRun usage = run_fopid({"paper", "--no-such-option"});
  EXPECT_EQ(exit_code(usage), 2);
}

// The optimiser comparison side by side (the fixture's run, the default) and one run at a time
// (--serial-comparison, one seed): the same runs. GWO and PSO evaluate on lanes either way and
// end bit for bit where they end side by side; sga, de and cmaes alone simulate on the scalar
// path, whose costs agree with the lanes' within 3e-13 relative (tests/tuner/
// test_side_by_side.cpp; on this budget no comparison between two such costs flips).
TEST_F(PaperQuick, ComparisonSideBySideEqualsOneAtATime) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const YAML::Node side = results();
  EXPECT_EQ(side["comparison_timing"]["runs"].as<std::string>(), "side by side");
  // 5 algorithms × 2 seeds × 6 × (2 + 1) evaluations. de and cmaes ask for one candidate at a
  // time after their initial population, each in a batch of its own: 2 · 6 batches at least
  // (which requests meet in a batch depends on timing: docs/tuner.md, "Runs side by side").
  EXPECT_EQ(side["comparison_timing"]["candidates"].as<int>(), 180);
  EXPECT_GE(side["comparison_timing"]["batches"].as<int>(), 12);
  EXPECT_LE(side["comparison_timing"]["batches"].as<int>(), 180);
  const std::string side_report = read(*dir_ / "report.md");
  EXPECT_NE(side_report.find("Every run goes side by side"), std::string::npos);
  EXPECT_NE(side_report.find("of it the algorithm [s]"), std::string::npos);

  // The one-at-a-time run is a second whole quick study, and under ASan + UBSan this binary is
  // the long pole of CI (965 s of the stage's 16 minutes in a fresh-clone run). There, the same
  // comparison of the runs alone and side by side is the library's (tests/tuner/
  // test_side_by_side.cpp, SideBySide.EveryRunEndsWhereItEndsAlone, also under the
  // sanitizers); what this adds, the command line and the report's wording, is not memory work.
  if (FOPID_TEST_SANITIZED) {
    GTEST_SKIP() << "the --serial-comparison run is left to the Release build";
  }
  const fs::path dir = fresh_dir("serial");
  const ChildRun serial =
      run_fopid({"paper", "--quick", "--no-plots", "--seeds", "1", "--serial-comparison",
                 "--scenario", kScenario.string(), "--out", dir.string()});
  ASSERT_EQ(exit_code(serial), 0) << serial.output;
  const YAML::Node one = YAML::LoadFile((dir / "results.json").string());
  EXPECT_EQ(one["comparison_timing"]["runs"].as<std::string>(), "one at a time");
  EXPECT_FALSE(one["comparison_timing"]["batches"]);
  const std::string report = read(dir / "report.md");
  EXPECT_NE(report.find("The runs go one at a time"), std::string::npos);
  EXPECT_EQ(report.find("of it the algorithm [s]"), std::string::npos);
  for (const char* a : {"gwo", "sga", "pso", "de", "cmaes"}) {
    SCOPED_TRACE(a);
    ASSERT_EQ(one["comparison"][a]["runs"].as<int>(), 1);
    EXPECT_GT(one["comparison"][a]["median_cpu_seconds"].as<double>(), 0.0);
    const double alone = one["comparison"][a]["final_cost"][0].as<double>();
    const double together = side["comparison"][a]["final_cost"][0].as<double>();  // seed 1
    if (std::string(a) == "gwo" || std::string(a) == "pso") {
      EXPECT_EQ(alone, together);
    } else {
      EXPECT_LE(std::abs(alone - together), 3e-13 * std::abs(alone));
    }
  }
  fs::remove_all(dir);
}

TEST(PaperCommand, SigintStopsEarlyAndStillWritesCompleteResults) {
  const fs::path dir = fresh_dir("sigint");
  const ChildRun r = run_fopid(
      {"paper", "--quick", "--no-plots", "--scenario", kScenario.string(), "--out", dir.string()},
      "[2/8] tuning FOPID", SIGINT);
  ASSERT_EQ(exit_code(r), 0) << r.output;
  EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
  const std::string report = read(dir / "report.md");
  EXPECT_NE(report.find("**interrupted**"), std::string::npos);
  EXPECT_NE(report.find("Where this model and the paper differ"), std::string::npos);  // the end
  const YAML::Node results = YAML::LoadFile((dir / "results.json").string());
  EXPECT_TRUE(results["interrupted"].as<bool>());
  // Stopped before it: the robust tuning is skipped, the robustness rows have the three sets.
  EXPECT_FALSE(results["robust_tuning"]["tuned"].as<bool>());
  EXPECT_NE(report.find("### Robust tuning (beyond the paper)\n\nNot run (interrupted)."),
            std::string::npos);
  for (const auto& row : results["robustness"]) {
    EXPECT_TRUE(row.second["fopid"]) << row.first;
    EXPECT_FALSE(row.second["fopid_robust"]) << row.first;
  }
  EXPECT_FALSE(fs::exists(dir / "tuning/robust-fopid"));
  fs::remove_all(dir);
}

// A run killed mid-way leaves the previous run's complete files as they were. The previous run
// is the fixture's (the same command but for the folder and the plots), copied: one quick run
// fewer than running it again (the longest test under the sanitizers).
TEST_F(PaperQuick, SigkillLeavesThePreviousCompleteFiles) {
  ASSERT_EQ(exit_code(*run_), 0) << run_->output;
  const fs::path dir = fresh_dir("sigkill");
  fs::copy(*dir_, dir, fs::copy_options::recursive);
  const std::vector<std::string> args{
      "paper", "--quick", "--no-plots", "--scenario", kScenario.string(), "--out", dir.string()};
  const std::string report = read(dir / "report.md"), results = read(dir / "results.json");
  ASSERT_FALSE(report.empty());
  const ChildRun killed = run_fopid(args, "[3/8]", SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(killed.status));
  EXPECT_EQ(read(dir / "report.md"), report);  // untouched: written last, atomically
  EXPECT_EQ(read(dir / "results.json"), results);
  fs::remove_all(dir);
}

}  // namespace
