// The velocity measurement (disturbance.hpp, docs/simulator.md "Velocity measurement"):
// `differentiated` is the filtered backward difference of the measured position — checked
// against a computation of its own from the true positions of the log — and then carries the
// position noise into ė, the D^μ input; `clean` is the paper's q̇_m = q̇.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "fopid/cli.hpp"
#include "fopid/simulator.hpp"
#include "sim_test_util.hpp"

using namespace fopid;

namespace {

// Joints 1 and 3 differentiated at `cutoff` Hz (none: the default), position noise `std` rad
// (white) on them over [1, 3) s; a 4 s run of the paper's reference, no saturation.
std::string sensor_yaml(const std::string& velocity, double std_dev, const std::string& cutoff) {
  std::string noise = "noise:\n  - {joints: [1, 3], std: " + std::to_string(std_dev) +
                      ", start: 1.0, end: 3.0, velocity: " + velocity;
  if (!cutoff.empty()) noise += ", velocity_cutoff: " + cutoff;
  return test::base_yaml(4.0) + "limits: {effort: 1.0e6}\n" + noise + "}\nseed: 5\n";
}

SimulationResult run(const std::string& yaml) {
  const Scenario sc = test::scenario_from(yaml);
  return simulate(sc, sc.gains, {.record = true, .decimation = 1});
}

// y_k = Σ_{j=1..k} (1 − a) a^(k−j) d_j + a^k y_0 with d_j = (q[j] − q[j−1]) / h and
// a = exp(−2π f_c h): the filter's impulse response summed directly (O(k²) over the run's
// first part, O(k) by the recursion beyond; written apart from VelocitySensor on purpose).
std::vector<double> filtered_difference(const std::vector<LogRow>& log, int joint, double h,
                                        double cutoff, bool noisy_position) {
  const double a = std::exp(-2.0 * std::numbers::pi * cutoff * h);
  std::vector<double> y(log.size());
  y[0] = log[0].qd(joint);
  const auto position = [&](std::size_t k) {
    return noisy_position ? log[k].q_measured(joint) : log[k].q(joint);
  };
  for (std::size_t k = 1; k < log.size(); ++k) {
    if (k < 300) {
      double sum = std::pow(a, static_cast<double>(k)) * y[0];
      for (std::size_t j = 1; j <= k; ++j) {
        sum += (1.0 - a) * std::pow(a, static_cast<double>(k - j)) *
               ((position(j) - position(j - 1)) / h);
      }
      y[k] = sum;
    } else {
      y[k] = a * y[k - 1] + (1.0 - a) * (position(k) - position(k - 1)) / h;
    }
  }
  return y;
}

}  // namespace

TEST(VelocitySensor, ZeroNoiseIsTheFilteredDifferenceOfTheTruePosition) {
  const SimulationResult r = run(sensor_yaml("differentiated", 0.0, "80"));
  ASSERT_FALSE(r.metrics.diverged);
  const double h = 1e-3;
  double worst = 0.0, lag = 0.0;
  for (int joint : {0, 2}) {
    const std::vector<double> y = filtered_difference(r.log, joint, h, 80.0, false);
    for (std::size_t k = 0; k < r.log.size(); ++k) {
      worst = std::max(worst, std::abs(r.log[k].qd_measured(joint) - y[k]));
      lag = std::max(lag, std::abs(r.log[k].qd_measured(joint) - r.log[k].qd(joint)));
    }
  }
  EXPECT_LT(worst, 2.5e-16);         // rad/s; measured 5.6e-17 (two ulps of the velocities)
  EXPECT_GT(lag, 1e-4);              // measured 1.8e-4 rad/s
  EXPECT_GT(lag, 1e-4);              // not the clean velocity: the filter's lag shows
  for (const LogRow& row : r.log) {  // the other joints stay clean
    for (int joint : {1, 3, 4, 5}) ASSERT_EQ(row.qd_measured(joint), row.qd(joint));
  }
}

TEST(VelocitySensor, DefaultCutoffIsATenthOfTheControlRate) {
  const SimulationResult given = run(sensor_yaml("differentiated", 0.001, "100"));
  const SimulationResult by_default = run(sensor_yaml("differentiated", 0.001, ""));
  ASSERT_EQ(given.log.size(), by_default.log.size());
  for (std::size_t k = 0; k < given.log.size(); ++k) {
    ASSERT_EQ(given.log[k].qd_measured, by_default.log[k].qd_measured) << k;
  }
  const Scenario sc = test::scenario_from(sensor_yaml("differentiated", 0.0, ""));
  EXPECT_DOUBLE_EQ(velocity_cutoff(sc.noise[0], sc.control_period), 100.0);
}

// With noise, ė (the D^μ input) carries the filtered difference of the noise: for white noise of
// std σ its stationary std is σ (1 − a)/h · sqrt(2/(1 + a)) (a = e^(−2π f_c h)); clean
// measurement keeps q̇_m = q̇ exactly and the torque far quieter.
TEST(VelocitySensor, NoiseReachesTheDerivativeInput) {
  const double sigma = 1e-4, h = 1e-3, cutoff = 100.0;
  const SimulationResult clean = run(sensor_yaml("clean", sigma, ""));
  const SimulationResult diff = run(sensor_yaml("differentiated", sigma, "100"));
  const SimulationResult clean_quiet = run(sensor_yaml("clean", 0.0, ""));
  const SimulationResult diff_quiet = run(sensor_yaml("differentiated", 0.0, "100"));
  ASSERT_FALSE(clean.metrics.diverged || diff.metrics.diverged);
  for (const LogRow& row : clean.log) ASSERT_EQ(row.qd_measured, row.qd);
  // The noise part of q̇_m: q̇_m minus the filtered difference of the run's own true positions.
  const std::vector<double> smooth = filtered_difference(diff.log, 0, h, cutoff, false);
  double s2 = 0.0, tau_clean = 0.0, tau_diff = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < diff.log.size(); ++k) {
    const double t = diff.log[k].t;
    if (t < 1.1 || t >= 2.9) continue;  // the window's stationary part
    const double noise = diff.log[k].qd_measured(0) - smooth[k];
    s2 += noise * noise;
    // The torque's noise: the noisy run against the same measurement without noise.
    tau_clean += std::pow(clean.log[k].tau_commanded(0) - clean_quiet.log[k].tau_commanded(0), 2);
    tau_diff += std::pow(diff.log[k].tau_commanded(0) - diff_quiet.log[k].tau_commanded(0), 2);
    ++count;
  }
  const double a = std::exp(-2.0 * std::numbers::pi * cutoff * h);
  const double predicted = sigma * (1.0 - a) / h * std::sqrt(2.0 / (1.0 + a));
  // Measured 0.974 (1 800 correlated samples: a few per cent of sampling error).
  EXPECT_NEAR(std::sqrt(s2 / count) / predicted, 1.0, 0.08);
  // The torque's noise: measured 491 times that of the clean measurement (0.60 N·m rms).
  EXPECT_GT(std::sqrt(tau_diff / tau_clean), 150.0);
}

// summary.json says which measurement and anti-windup a run had (a study compares both).
TEST(VelocitySensor, SummaryRecordsTheMeasurementAndTheAntiWindup) {
  Scenario sc = test::scenario_from(sensor_yaml("differentiated", 0.0, "") +
                                    "anti_windup: {method: back-calculation, tracking_time: "
                                    "0.25}\n");
  sc.horizon = 0.01;
  const SimulationResult r = simulate(sc, sc.gains);
  const nlohmann::json j =
      nlohmann::json::parse(summary_json(sc, sc.gains, r, check_feasibility(sc)));
  EXPECT_EQ(j["scenario"]["noise"][0]["velocity"], "differentiated");
  EXPECT_EQ(j["scenario"]["noise"][0]["velocity_cutoff_hz"].get<double>(), 100.0);
  EXPECT_EQ(j["scenario"]["anti_windup"]["method"], "back-calculation");
  EXPECT_EQ(j["scenario"]["anti_windup"]["tracking_time"].get<double>(), 0.25);
}

// A scenario built in code gets the loader's rules from simulate(): cut-off in (0, Nyquist],
// one cut-off per differentiated joint.
TEST(VelocitySensor, SimulateRefusesABadCutoff) {
  const Scenario good = test::scenario_from(sensor_yaml("differentiated", 0.0, "500"));
  EXPECT_EQ(velocity_measurement_violation(good.noise, good.dof(), good.control_period), "");
  const auto refusal = [](const Scenario& sc) -> std::string {
    try {
      (void)simulate(sc, sc.gains);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "<accepted>";
  };
  Scenario sc = good;
  sc.noise[0].velocity_cutoff_hz = 501.0;
  EXPECT_NE(refusal(sc).find("noise[0].velocity_cutoff: 501 Hz is above the Nyquist frequency"),
            std::string::npos)
      << refusal(sc);
  sc.noise[0].velocity_cutoff_hz = -1.0;
  EXPECT_NE(refusal(sc).find("noise[0].velocity_cutoff: must be > 0"), std::string::npos);
  sc = good;
  sc.noise.push_back(sc.noise[0]);
  sc.noise[1].velocity_cutoff_hz = 50.0;
  EXPECT_NE(refusal(sc).find("noise[1].velocity_cutoff: joint 1 is differentiated by an earlier "
                             "entry with another cut-off (500 Hz)"),
            std::string::npos)
      << refusal(sc);
}
