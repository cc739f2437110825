// Scenario loading: the shipped scenarios load; every file of the bad-scenario corpus is
// refused with the key, line and column it names (first line "# expect: <text>"); CLI exit codes;
// summary.json and trajectory.csv read back to the very doubles the run computed.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "../common/scratch_dir.hpp"
#include "fopid/cli.hpp"
#include "fopid/scenario_yaml.hpp"
#include "rdyn/io.hpp"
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

// The full-memory operator methods cost N² multiply-adds per joint over a run of N steps: a
// scenario where that reaches seconds per simulation loads, with a warning naming the key.
TEST(Scenarios, FullMemoryMethodOnALongHorizonIsWarnedOf) {
  const std::string paper =
      rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  const auto with = [&](const std::string& method, const std::string& horizon) {
    std::string yaml = std::regex_replace(paper, std::regex("method: soe"), "method: " + method);
    return std::regex_replace(yaml, std::regex("\nhorizon: 10.0"), "\nhorizon: " + horizon);
  };
  const auto notes_of = [&](const std::string& yaml) {
    std::ostringstream notes;
    LoadOptions o = corpus_options();
    o.dynamics.notes = &notes;
    const Scenario sc = parse_scenario(yaml, "long.yaml", FOPID_SOURCE_DIR, o);
    EXPECT_GT(sc.horizon, 9.0);
    return notes.str();
  };
  const std::string gl = notes_of(with("gl", "100.0"));
  EXPECT_NE(gl.find("warning: long.yaml:"), std::string::npos) << gl;
  EXPECT_NE(gl.find(": operator.method: gl sums the whole history at every step: about 6.0e+10 "
                    "multiply-adds per simulation (N² per joint, N = 100000 control steps)"),
            std::string::npos)
      << gl;
  EXPECT_NE(notes_of(with("direct", "100.0")).find("operator.method: direct sums"),
            std::string::npos);
  // The paper's 10 s (6e8) and soe at any horizon: no warning.
  EXPECT_EQ(notes_of(with("gl", "10.0")).find("warning"), std::string::npos);
  EXPECT_EQ(notes_of(with("soe", "100.0")).find("warning"), std::string::npos);
}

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

// model_options selects the chain like urdf2dyn's options; the compiled-in code is of the
// default chain, so any other options get JIT-compiled code of their own chain.
TEST(Scenarios, ModelOptionsSelectTheChain) {
  const auto load = [](const std::string& options, int dof) {
    std::string q = dof == 1 ? "[0.0]" : "[0.0, 0.0]";
    const std::string yaml = "model: planar_2r.urdf\n" + options + "trajectory: {q_init: " + q +
                             ", q_fin: " + q + ", duration: 1.0}\nhorizon: 2.0\n";
    return parse_scenario(yaml, "inline.yaml", FOPID_SOURCE_DIR, corpus_options());
  };
  EXPECT_EQ(load("", 2).model->info().implementation, "generated");
  EXPECT_EQ(load("model_options: {}\n", 2).model->info().implementation, "generated");
  const Scenario locked = load("model_options: {lock: {joint_2: 0.5}}\n", 1);
  EXPECT_EQ(locked.dof(), 1);
  EXPECT_EQ(locked.model->info().code_source, "jit");  // not the compiled-in code's chain
  const Scenario tip = load("model_options: {tip: tool0, allow_nonphysical_inertia: true}\n", 2);
  EXPECT_EQ(tip.model->info().code_source, "jit");
  // The locked joint's mass is lumped: M of the 1-DoF model depends on the lock value.
  JointMatrix m_half, m_zero;
  JointVector b;
  const JointVector q = JointVector::Zero(1);
  locked.model->mass_and_bias(q, q, m_half, b);
  load("model_options: {lock: {joint_2: 0}}\n", 1).model->mass_and_bias(q, q, m_zero, b);
  EXPECT_GT(std::abs(m_half(0, 0) - m_zero(0, 0)), 1e-3);
}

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
  EXPECT_EQ(run({"fopid", "check", paper}), kExitInfeasible);  // joint 2, as published
  // No shipped scenario is feasible; tune_quick.yaml is once its joint-1 limit (60 N·m, the
  // reference needs 86) is raised.
  const fs::path scratch = fopid_test::scratch_dir("cli_exit_codes");
  const fs::path feasible = scratch / "feasible_quick.yaml";
  std::ofstream(feasible) << std::regex_replace(
      rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml"),
      std::regex(R"(effort: \[60, 30\])"), "effort: [100, 30]");
  EXPECT_EQ(run({"fopid", "check", feasible.string()}), kExitOk);
  EXPECT_EQ(run({"fopid", "check", "no_such.yaml"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "simulate", paper, "--gains", "1,2,3"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "simulate", paper, "--gains", "1,2,3,1.5,0.5"}), kExitUsage);
  EXPECT_EQ(run({"fopid", "simulate", paper, "--gains", "-1,2,3,0.5,0.5"}), kExitUsage);
  const fs::path blocked = scratch / "blocked_file";
  std::ofstream(blocked) << "x";  // a file where the output folder should be
  EXPECT_EQ(run({"fopid", "simulate", paper, "--out", blocked.string()}), kExitFailure);
}

TEST(Cli, GainsOverrideAndSummaryKeys) {
  const fs::path out_dir = fopid_test::scratch_dir("cli_gains") / "out";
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
  const nlohmann::json j = nlohmann::json::parse(json);
  ASSERT_EQ(j["gains"]["kp"].size(), 6u);
  for (const auto& kp : j["gains"]["kp"]) EXPECT_EQ(kp.get<double>(), 100.0);
  EXPECT_EQ(j["gains"]["mu"][5].get<double>(), 1.0);
  std::ifstream csv(out_dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,q1,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1001);  // every 10 ms over 10 s
}

namespace {

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

}  // namespace

// Doubles that %.12g (the old writer) could not carry: they must come back bit for bit, and
// NaN / inf must become null (JSON has neither).
TEST(Cli, SummaryJsonNumbersReadBackBitExactly) {
  const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  SimulationResult r = simulate(sc, sc.gains);
  const double awkward[] = {0.1 + 0.2,
                            1.0 / 3.0,
                            std::nextafter(1.0, 2.0),
                            5e-324,
                            -2.2250738585072014e-308,
                            1.7976931348623157e308};
  r.metrics.itae = awkward[0];
  r.metrics.iae = awkward[1];
  r.metrics.ise = awkward[2];
  r.metrics.itse = awkward[3];
  r.metrics.energy = awkward[4];
  r.metrics.cost = awkward[5];
  r.metrics.divergence_time = std::numeric_limits<double>::quiet_NaN();
  r.metrics.max_abs_error(0) = std::numeric_limits<double>::infinity();
  const nlohmann::json j =
      nlohmann::json::parse(summary_json(sc, sc.gains, r, check_feasibility(sc)));
  const char* keys[] = {"itae", "iae", "ise", "itse", "energy", "cost"};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(bits(j[keys[k]].get<double>()), bits(awkward[k])) << keys[k];
  }
  EXPECT_TRUE(j["divergence_time"].is_null());
  EXPECT_TRUE(j["max_abs_error"][0].is_null());
  EXPECT_EQ(bits(j["max_abs_error"][1].get<double>()), bits(r.metrics.max_abs_error(1)));
  EXPECT_EQ(bits(j["scenario"]["control_period"].get<double>()), bits(sc.control_period));
  EXPECT_EQ(j["scenario"]["seed"].get<std::uint64_t>(), sc.seed);
}

// The files `fopid simulate` writes hold the run's numbers exactly: the same run in-process
// gives the same bits in summary.json and in the last row of trajectory.csv.
TEST(Cli, SimulateFilesReadBackToTheRunsDoubles) {
  const fs::path scenario = fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml";
  const fs::path out_dir = fopid_test::scratch_dir("cli_round_trip") / "out";
  std::ostringstream out, err;
  ASSERT_EQ(run_simulate({.scenario = scenario, .out_dir = out_dir}, out, err), kExitOk)
      << err.str();
  const Scenario sc = load_scenario(scenario);
  const SimulationResult r = simulate(sc, sc.gains, {.record = true});
  std::ifstream in(out_dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(bits(j["itae"].get<double>()), bits(r.metrics.itae));
  EXPECT_EQ(bits(j["energy"].get<double>()), bits(r.metrics.energy));
  for (int i = 0; i < sc.dof(); ++i) {
    EXPECT_EQ(bits(j["peak_torque_applied"][i].get<double>()),
              bits(r.metrics.peak_torque_applied(i)));
  }
  std::ifstream csv(out_dir / "trajectory.csv");
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  ASSERT_FALSE(r.log.empty());
  const LogRow& row = r.log.back();
  std::vector<double> expected{row.t};
  for (const JointVector* v :
       {&row.q, &row.qd, &row.q_desired, &row.error, &row.tau_commanded, &row.tau_applied})
    expected.insert(expected.end(), v->data(), v->data() + v->size());
  std::stringstream cells(last);
  std::size_t k = 0;
  for (std::string cell; std::getline(cells, cell, ','); ++k) {
    ASSERT_LT(k, expected.size());
    EXPECT_EQ(bits(std::strtod(cell.c_str(), nullptr)), bits(expected[k])) << "column " << k;
  }
  EXPECT_EQ(k, expected.size());
  fs::remove_all(out_dir);
}
