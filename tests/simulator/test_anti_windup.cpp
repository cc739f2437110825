// Anti-windup of the integral term (controller.hpp, docs/simulator.md "Anti-windup"):
// the integrator's input follows the stated rule for the batched soe operators (one λ), the
// per-joint operators (mixed λ) and the integer integrator (λ = 1); `none` is the unchanged
// loop; on the paper task, where joint 2 saturates, conditional integration and
// back-calculation reduce the windup; bad settings are refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

#include "fopid/controller.hpp"
#include "fopid/simulator.hpp"
#include "sim_test_util.hpp"

namespace fs = std::filesystem;
using namespace fopid;

namespace {

const Scenario& paper() {
  static const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  return sc;
}

Scenario with(const Scenario& base, AntiWindupMethod method, double tracking_time = 0.0) {
  Scenario sc = base;
  sc.anti_windup = {.method = method, .tracking_time = tracking_time};
  return sc;
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// The integral term ki I^λ x of joint i alone, from a law with kp = kd = 0 and q̈_d = 0.
struct LawProbe {
  Gains gains;
  OperatorOptions options;
  OperatorBank bank;
  FopidLaw law;
  LawProbe(const Gains& g, const AntiWindup& a)
      : gains(g), options(), bank(OperatorBank::build(g, options)), law(g, bank, a) {}
};

// Runs `steps` steps of a 3-joint law with made-up errors and clamps, and checks every step's
// integral term against ki · (a lone I^λ operator fed the rule's input, computed here).
void expect_integrator_input_rule(const JointVector& lambda, const AntiWindup& a) {
  const int n = 3;
  Gains g = Gains::uniform(n, 0.0, 7.0, 0.0, 0.5, 1.0);
  g.lambda = lambda;
  g.ki << 7.0, 3.0, 0.0;  // joint 3: no integral term (its correction must be skipped)
  LawProbe probe(g, a);
  std::vector<FractionalOperator> lone;
  for (int i = 0; i < n; ++i) {
    lone.push_back(make_operator({.kind = OperatorKind::kIntegral,
                                  .order = lambda(i),
                                  .method = probe.options.method,
                                  .step = probe.options.control_period,
                                  .horizon = probe.options.horizon,
                                  .epsilon = probe.options.epsilon}));
  }
  JointMatrix mass = JointMatrix::Identity(n, n);
  mass.diagonal() << 2.0, 0.5, 4.0;
  mass(0, 1) = mass(1, 0) = 0.3;  // off-diagonal terms must not enter Δv_i
  ReferenceSample ref;
  ref.position = JointVector::Zero(n);
  ref.velocity = JointVector::Zero(n);
  ref.acceleration = JointVector::Zero(n);
  JointVector tau_cmd_prev = JointVector::Zero(n), tau_prev = JointVector::Zero(n);
  JointVector q(n), qd = JointVector::Zero(n), v, tau_cmd(n), tau(n);
  double worst = 0.0;
  int clamped_steps = 0, shaped = 0;
  for (int k = 0; k < 400; ++k) {
    // Errors of both signs; the clamp active on some steps, from above and from below.
    JointVector e(n);
    e << std::sin(0.05 * k), 0.5 * std::cos(0.031 * k), 0.2;
    q = -e;
    probe.law.step(ref, q, qd, v);
    for (int i = 0; i < n; ++i) {
      const double excess = tau_cmd_prev(i) - tau_prev(i);  // previous step's clamp
      double x = e(i);
      if (a.method == AntiWindupMethod::kConditional && g.ki(i) * e(i) * excess > 0.0) x = 0.0;
      if (a.method == AntiWindupMethod::kBackCalculation && g.ki(i) != 0.0) {
        x = e(i) - excess / mass(i, i) / (g.ki(i) * std::pow(a.tracking_time, lambda(i)));
      }
      shaped += x != e(i);
      const double expected = g.ki(i) * lone[static_cast<std::size_t>(i)].step(x);
      worst = std::max(worst, std::abs(v(i) - expected) / (1.0 + std::abs(expected)));
    }
    for (int i = 0; i < n; ++i) {
      tau_cmd(i) = 10.0 * std::sin(0.02 * k + i);
      const double limit = 6.0;
      tau(i) = std::clamp(tau_cmd(i), -limit, limit);
      clamped_steps += tau(i) != tau_cmd(i);
    }
    probe.law.saturation_feedback(tau_cmd, tau, mass);
    tau_cmd_prev = tau_cmd;
    tau_prev = tau;
  }
  EXPECT_GT(clamped_steps, 100);
  // The rule changed the input on many steps (none never does); measured 211 (conditional) and 496
  // (back-calculation) of 1200.
  if (a.method == AntiWindupMethod::kNone) {
    EXPECT_EQ(shaped, 0);
  } else {
    EXPECT_GT(shaped, 100);
  }
  // The batch sums its modes in another order than a lone operator: rounding only (measured
  // up to 6.6e-16 relative).
  EXPECT_LT(worst, 2e-15);
}

}  // namespace

TEST(AntiWindup, RegistryNamesAndRefusals) {
  EXPECT_EQ(anti_windup_names(), "none, conditional, back-calculation");
  for (const AntiWindupDescription& d : registered_anti_windup()) {
    EXPECT_EQ(parse_anti_windup(d.name), d.method);
    EXPECT_EQ(to_string(d.method), d.name);
  }
  EXPECT_THROW((void)parse_anti_windup("clamping"), std::invalid_argument);
  const Gains g = Gains::uniform(2, 1, 1, 1, 0.5, 0.9);
  const OperatorBank bank = OperatorBank::build(g, {});
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    try {
      FopidLaw law(g, bank, {.method = AntiWindupMethod::kBackCalculation, .tracking_time = bad});
      FAIL() << "accepted tracking_time " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("anti_windup.tracking_time: must be > 0"),
                std::string::npos)
          << e.what();
    }
  }
  // simulate() refuses the same through validate(scenario).
  Scenario sc =
      with(test::scenario_from(test::base_yaml(0.05)), AntiWindupMethod::kBackCalculation, 0.0);
  EXPECT_THROW((void)simulate(sc, sc.gains), ScenarioError);
  sc.anti_windup.method = static_cast<AntiWindupMethod>(7);
  EXPECT_THROW((void)simulate(sc, sc.gains), ScenarioError);
}

TEST(AntiWindup, IntegratorInputRuleBatchedFractional) {
  const JointVector lambda = JointVector::Constant(3, 0.3);  // one order: SoeQuadratureBatch
  expect_integrator_input_rule(
      lambda, {.method = AntiWindupMethod::kBackCalculation, .tracking_time = 0.05});
  expect_integrator_input_rule(lambda, {.method = AntiWindupMethod::kConditional});
  expect_integrator_input_rule(lambda, {});
}

TEST(AntiWindup, IntegratorInputRulePerJointAndInteger) {
  JointVector mixed(3);
  mixed << 0.3, 0.7, 1.0;  // per-joint operators: soe, soe, trapezoid
  const JointVector integer = JointVector::Constant(3, 1.0);  // the IOPID's trapezoidal rule
  for (const JointVector& lambda : {mixed, integer}) {
    expect_integrator_input_rule(
        lambda, {.method = AntiWindupMethod::kBackCalculation, .tracking_time = 0.2});
    expect_integrator_input_rule(lambda, {.method = AntiWindupMethod::kConditional});
  }
}

// `none` is the loop of the paper: the same run, bit for bit, as a scenario without the key, and
// the paper task's figures as before anti-windup existed (commit 0da7f30, the same build type).
TEST(AntiWindup, NoneIsTheUnchangedLoop) {
  const SimulationOptions record{.record = true, .decimation = 1};
  const SimulationResult base = simulate(paper(), paper().gains, record);
  const SimulationResult none =
      simulate(with(paper(), AntiWindupMethod::kNone, 0.0), paper().gains, record);
  ASSERT_EQ(base.log.size(), none.log.size());
  for (std::size_t k = 0; k < base.log.size(); ++k) {
    ASSERT_EQ(base.log[k].q, none.log[k].q) << k;
    ASSERT_EQ(base.log[k].tau_commanded, none.log[k].tau_commanded) << k;
  }
  EXPECT_EQ(bits(base.metrics.itae), bits(none.metrics.itae));
  // The doubles `fopid simulate` wrote before anti-windup existed (summary.json). They were
  // bit-equal then; the generated dynamics' one-call sin/cos (within 1 ulp of libm) has since
  // moved them by at most 1.6e-15 relative (measured), hence the bound of a few times that. The
  // FOPID's moved again with the soe kernel built by the trapezoidal rule instead of the reduced
  // Gauss quadrature (both within ε = 1e-10 of k_α; docs/fractional.md): by 1.9e-14 (measured).
  const auto near = [](double value, double before, double relative) {
    return std::abs(value - before) <= relative * std::abs(before);
  };
  EXPECT_TRUE(near(base.metrics.itae, 32.72139017085625, 5e-14)) << base.metrics.itae;
  EXPECT_TRUE(near(base.metrics.peak_torque_commanded(1), 142936.8849045185, 5e-14))
      << base.metrics.peak_torque_commanded(1);
  const Metrics iopid = simulate(paper(), Gains::uniform(6, 131.1, 155.0, 200.0, 1.0, 1.0)).metrics;
  EXPECT_TRUE(near(iopid.itae, 33.44875949025567, 5e-15)) << iopid.itae;
  EXPECT_TRUE(near(iopid.peak_torque_commanded(1), 122686.80266783669, 5e-15))
      << iopid.peak_torque_commanded(1);
}

// The paper task: joint 2 cannot hold q_fin under its 800 N·m limit (eq. (23)) for the last
// 1.9 s, and without anti-windup Table 2's gains command 1.43e5 N·m there. Both methods cut
// the commanded peak and the ITAE. The runs are deterministic: the expected ratios are the
// measured ones (docs/simulator.md, "Anti-windup on the paper task"), ±2 % for another libm.
struct WindupCase {
  Gains gains;
  double conditional_peak, back_peak;  // peak |τ_cmd,2| over the one without anti-windup
  double conditional_itae, back_itae;  // ITAE over the one without
};

void expect_less_windup(const WindupCase& c) {
  const Metrics none = simulate(paper(), c.gains).metrics;
  const Metrics conditional =
      simulate(with(paper(), AntiWindupMethod::kConditional), c.gains).metrics;
  const Metrics back =
      simulate(with(paper(), AntiWindupMethod::kBackCalculation, 0.1), c.gains).metrics;
  ASSERT_FALSE(none.diverged || conditional.diverged || back.diverged);
  EXPECT_GT(none.peak_torque_commanded(1), 1e5);  // the 1.4e5 N·m
  EXPECT_GT(none.saturated_time(1), 1.8);
  const auto ratio = [&](const Metrics& m) {
    return m.peak_torque_commanded(1) / none.peak_torque_commanded(1);
  };
  EXPECT_NEAR(ratio(conditional), c.conditional_peak, 0.02 * c.conditional_peak);
  EXPECT_NEAR(ratio(back), c.back_peak, 0.02 * c.back_peak);
  EXPECT_NEAR(conditional.itae / none.itae, c.conditional_itae, 0.02 * c.conditional_itae);
  EXPECT_NEAR(back.itae / none.itae, c.back_itae, 0.02 * c.back_itae);
  // Only joint 2 is clamped for long; the applied torque still respects every limit.
  EXPECT_LE(back.peak_torque_applied(1), 800.0);
}

TEST(AntiWindup, ReducesWindupOnThePaperTask) {
  // λ = 0.106, μ = 0.99 (Table 2): batched soe operators.
  expect_less_windup({paper().gains, 0.8095, 0.5647, 30.3182 / 32.7214, 24.8722 / 32.7214});
}

TEST(AntiWindup, ReducesWindupForTheIntegerIntegrator) {
  // λ = μ = 1 (the IOPID): the trapezoidal integral, per-joint operators.
  expect_less_windup({Gains::uniform(6, 131.1, 155.0, 200.0, 1.0, 1.0), 0.9051, 0.2191,
                      32.7861 / 33.4488, 19.8293 / 33.4488});
}

// Without a clamp there is nothing to correct: every method is the plain loop, bit for bit.
TEST(AntiWindup, WithoutSaturationEveryMethodIsThePlainLoop) {
  Scenario sc = test::scenario_from(test::base_yaml(3.0) + "limits: {effort: 1.0e7}\n");
  const SimulationResult none = simulate(sc, sc.gains, {.record = true});
  for (const Scenario& other : {with(sc, AntiWindupMethod::kConditional),
                                with(sc, AntiWindupMethod::kBackCalculation, 0.05)}) {
    const SimulationResult r = simulate(other, other.gains, {.record = true});
    ASSERT_EQ(r.log.size(), none.log.size());
    for (std::size_t k = 0; k < r.log.size(); ++k) ASSERT_EQ(r.log[k].q, none.log[k].q) << k;
    EXPECT_EQ(bits(r.metrics.itae), bits(none.metrics.itae));
  }
  EXPECT_EQ(none.metrics.saturated_time.maxCoeff(), 0.0);
}
