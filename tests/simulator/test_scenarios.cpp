// Scenario loading: the shipped scenarios load; every file of the bad-scenario corpus is
// refused with the key, line and column it names (first line "# expect: <text>"); CLI exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "fopid/cli.hpp"
#include "fopid/scenario_yaml.hpp"
#include "sim_test_util.hpp"

namespace fs = std::filesystem;
using namespace fopid;

namespace {

LoadOptions corpus_options() {
  LoadOptions o;
  o.models_dir = FOPID_MODELS_DIR;
  return o;
}

std::vector<std::string> corpus() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(FOPID_TEST_DATA_DIR) / "bad_scenarios")) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST(Scenarios, ShippedScenariosLoad) {
  for (const auto& e : fs::directory_iterator(fs::path(FOPID_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario sc = load_scenario(e.path());
    EXPECT_GT(sc.dof(), 0) << e.path();
    EXPECT_EQ(sc.effort_limit.size(), sc.dof()) << e.path();
    EXPECT_EQ(sc.model->info().implementation, "generated") << e.path();
  }
  const Scenario paper = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  EXPECT_DOUBLE_EQ(paper.gains.kp(0), 131.1);
  EXPECT_DOUBLE_EQ(paper.gains.lambda(5), 0.106);
  EXPECT_DOUBLE_EQ(paper.gains.mu(2), 0.99);
  EXPECT_DOUBLE_EQ(paper.reference.duration(), 10.0);
  EXPECT_EQ(paper.noise.size(), 1u);
  EXPECT_EQ(paper.noise[0].joints, std::vector<int>{0});
  EXPECT_EQ(paper.disturbances.size(), 1u);
  EXPECT_DOUBLE_EQ(paper.disturbances[0].start, 5.0);
}

class BadScenario : public testing::TestWithParam<std::string> {};

TEST_P(BadScenario, IsRefusedWithKeyLineAndColumn) {
  const fs::path path = fs::path(FOPID_TEST_DATA_DIR) / "bad_scenarios" / (GetParam() + ".yaml");
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  ASSERT_EQ(first.rfind("# expect: ", 0), 0u) << "first line must be '# expect: ...'";
  const std::string expected = first.substr(10);
  try {
    load_scenario(path, corpus_options());
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(expected), std::string::npos) << message;
    EXPECT_TRUE(std::regex_search(message, std::regex(R"(\.yaml:\d+:\d+: )"))) << message;
  }
  // And the command says so with exit code 2.
  std::ostringstream out, err;
  EXPECT_EQ(run_check({.scenario = path}, out, err), kExitUsage);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadScenario, testing::ValuesIn(corpus()),
                         [](const testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

TEST(Cli, ExitCodes) {
  const std::string paper = std::string(FOPID_SOURCE_DIR) + "/scenarios/paper.yaml";
  const auto run = [](std::vector<std::string> args) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    std::ostringstream out, err;
    return run_cli(static_cast<int>(argv.size()), argv.data(), out, err);
  };
  EXPECT_EQ(run({"fopid"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "frobnicate"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "--help"}), kExitOk);
  EXPECT_EQ(run({"fopid", "check", paper}), kExitOk);
  EXPECT_EQ(run({"fopid", "check", "no_such.yaml"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "simulate", paper, "--gains", "1,2,3"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "simulate", paper, "--gains", "1,2,3,1.5,0.5"}), kExitUsage);
  const fs::path blocked = fs::path(testing::TempDir()) / "fopid_blocked_file";
  std::ofstream(blocked) << "x";  // a file where the output folder should be
  EXPECT_EQ(run({"fopid", "simulate", paper, "--out", blocked.string()}), kExitFailure);
}

TEST(Cli, GainsOverrideAndSummaryKeys) {
  const fs::path out_dir = fs::path(testing::TempDir()) / "fopid_cli_gains";
  fs::remove_all(out_dir);
  std::ostringstream out, err;
  ASSERT_EQ(run_simulate({.scenario = fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml",
                          .gains = "100,10,50,1,1",
                          .out_dir = out_dir},
                         out, err),
            kExitOk)
      << err.str();
  EXPECT_NE(err.str().find("joint 2"), std::string::npos);  // infeasibility warning
  std::ifstream in(out_dir / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  for (const char* key :
       {"\"itae\"", "\"iae\"", "\"ise\"", "\"itse\"", "\"max_abs_error\"", "\"settling_time\"",
        "\"peak_torque_commanded\"", "\"peak_torque_applied\"", "\"torque_limit\"",
        "\"saturated_time\"", "\"energy\"", "\"diverged\"", "\"gains\"", "\"seed\"",
        "\"feasibility\"", "\"scenario\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_NE(json.find("\"kp\": [100, 100"), std::string::npos);
  std::ifstream csv(out_dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,q1,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1001);  // every 10 ms over 10 s
}
