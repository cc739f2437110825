// The closed loop against the error equation (14): with a perfect model, no saturation and no
// friction mismatch, every joint's error obeys e'' + kp e + ki I^λ e + kd D^μ e = 0. The oracle
// (scripts/oracles/closed_loop_oracle.py) inverts its Laplace transform with mpmath; the
// simulated error must converge to it at least at first order in the control period h (the
// zero-order hold on the torque is first order).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "fopid/simulator.hpp"
#include "sim_test_util.hpp"

using namespace fopid;

namespace {

struct OraclePoint {
  double t, e;
};

std::map<std::string, std::vector<OraclePoint>> read_oracle() {
  std::ifstream in(std::string(FOPID_TEST_DATA_DIR) + "/oracles/closed_loop.csv");
  std::map<std::string, std::vector<OraclePoint>> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::vector<std::string> f;
    std::string item;
    while (std::getline(s, item, ',')) f.push_back(item);
    out[f[0]].push_back({std::stod(f[6]), std::stod(f[7])});
  }
  return out;
}

const JointVector kOffsets = (JointVector(6) << 0.1, -0.05, 0.08, 0.1, -0.1, 0.05).finished();

// Max over joints and oracle times of |e_sim(t) − e0 e_oracle(t)| with e0 = −offset.
double max_error(const std::vector<OraclePoint>& oracle, const std::string& gains, double h,
                 const std::string& friction) {
  std::ostringstream yaml;
  yaml << test::base_yaml(5.0, friction) << "initial_offset: [0.1, -0.05, 0.08, 0.1, -0.1, 0.05]\n"
       << "limits: {effort: 1.0e9}\ncontrol_period: " << h << "\nintegration_step: " << h
       << "\noutput: {decimation: 1}\n";
  std::string text = yaml.str();
  const std::size_t g = text.find("gains:");
  text.replace(g, text.find('\n', g) - g, "gains: " + gains);
  const Scenario sc = test::scenario_from(text);
  const SimulationResult r = simulate(sc, sc.gains, {.record = true});
  EXPECT_FALSE(r.metrics.diverged);
  double worst = 0.0;
  for (const OraclePoint& p : oracle) {
    const std::size_t k = static_cast<std::size_t>(std::lround(p.t / h));
    if (std::abs(static_cast<double>(k) * h - p.t) > 1e-9) continue;  // not a sample time
    EXPECT_NEAR(r.log.at(k).t, p.t, 1e-12);
    for (int i = 0; i < 6; ++i) {
      worst = std::max(worst, std::abs(r.log[k].error(i) - (-kOffsets(i)) * p.e));
    }
  }
  return worst;
}

void check_convergence(const std::vector<OraclePoint>& oracle, const std::string& gains,
                       const std::string& friction, double tolerance_at_1ms) {
  const double e2 = max_error(oracle, gains, 2e-3, friction);
  const double e1 = max_error(oracle, gains, 1e-3, friction);
  const double e05 = max_error(oracle, gains, 5e-4, friction);
  std::cout << "max |e - oracle| at h = 2, 1, 0.5 ms: " << e2 << ", " << e1 << ", " << e05
            << "  (ratios " << e2 / e1 << ", " << e1 / e05 << ")\n";
  EXPECT_LT(e1, tolerance_at_1ms);
  EXPECT_GT(e2 / e1, 1.5);  // first order: the ratio tends to 2 as h -> 0
  EXPECT_GT(e1 / e05, 1.5);
}

}  // namespace

TEST(ClosedLoop, FopidMatchesTheFractionalErrorEquation) {
  const auto oracle = read_oracle();
  check_convergence(oracle.at("fopid"), "{kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}",
                    "{plant: false, compensate: false}", 2e-4);
}

TEST(ClosedLoop, IntegerPidMatchesTheClosedForm) {
  const auto oracle = read_oracle();
  check_convergence(oracle.at("pid"), "{kp: 131.1, ki: 155, kd: 200, lambda: 1, mu: 1}",
                    "{plant: false, compensate: false}", 2e-4);
}

// Friction in plant and controller (same smooth sign) cancels in continuous time; with an
// armature that keeps the friction slope resolvable, the loop still follows equation (14).
TEST(ClosedLoop, CompensatedFrictionStillFollowsTheErrorEquation) {
  const auto oracle = read_oracle();
  const std::string gains = "{kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}";
  std::ostringstream yaml;
  const double h = 1e-3;
  yaml << test::base_yaml(5.0, "{plant: true, compensate: true, velocity_scale: 0.05}")
       << "initial_offset: [0.1, -0.05, 0.08, 0.1, -0.1, 0.05]\n"
       << "armature: [2, 2, 2, 0.5, 0.5, 0.5]\nlimits: {effort: 1.0e9}\n";
  const Scenario sc = test::scenario_from(yaml.str());
  const SimulationResult r = simulate(sc, sc.gains, {.record = true, .decimation = 1});
  double worst = 0.0;
  for (const OraclePoint& p : oracle.at("fopid")) {
    const std::size_t k = static_cast<std::size_t>(std::lround(p.t / h));
    for (int i = 0; i < 6; ++i) {
      worst = std::max(worst, std::abs(r.log.at(k).error(i) + kOffsets(i) * p.e));
    }
  }
  std::cout << "with compensated friction: max |e - oracle| = " << worst << "\n";
  EXPECT_LT(worst, 2e-3);
}
