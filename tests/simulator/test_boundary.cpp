// The core's boundary: simulate() and FopidLaw refuse inputs they cannot run correctly (sizes,
// NaN/inf, ranges, a bank built for other gains) with a message naming the problem, and
// computed_torque is eq. (12) with the armature on M̂'s diagonal.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "../common/refusal.hpp"
#include "fopid/controller.hpp"
#include "fopid/simulator.hpp"
#include "sim_test_util.hpp"

using namespace fopid;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const Scenario& short_run() {
  static const Scenario sc = test::scenario_from(test::base_yaml(0.05));
  return sc;
}

using fopid_test::refusal_of;

std::string gains_refusal(const Gains& g) {
  return refusal_of<std::invalid_argument>([&] { (void)simulate(short_run(), g); });
}

std::string scenario_refusal(const Scenario& sc) {
  return refusal_of<ScenarioError>([&] { (void)simulate(sc, sc.gains); });
}

}  // namespace

TEST(Boundary, TheReferenceRunIsAccepted) {
  EXPECT_EQ(scenario_refusal(short_run()), "<accepted>");
  EXPECT_EQ(simulate(short_run(), short_run().gains).steps, 50);
}

TEST(Boundary, GainsOfTheWrongSizeAreRefused) {
  EXPECT_EQ(gains_refusal(Gains::uniform(5, 131.1, 155, 200, 0.106, 0.99)),
            "kp: needs 6 values, got 5");
  Gains g = short_run().gains;
  g.mu = JointVector::Constant(7, 0.99);
  EXPECT_EQ(gains_refusal(g), "mu: needs 6 values, got 7");
}

TEST(Boundary, NonFiniteGainsAreRefused) {
  Gains g = short_run().gains;
  g.kd(2) = kNan;
  EXPECT_EQ(gains_refusal(g), "kd: not finite");
  g = short_run().gains;
  g.ki(0) = kInf;
  EXPECT_EQ(gains_refusal(g), "ki: not finite");
  g = short_run().gains;
  g.lambda(5) = kNan;
  EXPECT_EQ(gains_refusal(g), "lambda: not finite");
}

TEST(Boundary, OrdersOutOfRangeAreRefused) {
  Gains g = short_run().gains;
  g.lambda(1) = 1.5;
  EXPECT_EQ(gains_refusal(g), "lambda: must be in (0, 1], got 1.5");
  g = short_run().gains;
  g.mu(3) = 2.0;
  EXPECT_EQ(gains_refusal(g), "mu: must be in (0, 2), got 2");
}

TEST(Boundary, NonFiniteInitialStateIsRefused) {
  Scenario sc = short_run();
  sc.initial_offset(1) = kNan;
  EXPECT_EQ(scenario_refusal(sc), "test: initial_offset is not finite");
  sc = short_run();
  sc.initial_velocity(4) = -kInf;
  EXPECT_EQ(scenario_refusal(sc), "test: initial_velocity is not finite");
  sc = short_run();
  sc.armature(0) = kInf;
  EXPECT_EQ(scenario_refusal(sc), "test: armature is not finite");
}

TEST(Boundary, ScenarioVectorsOfTheWrongSizeAreRefused) {
  Scenario sc = short_run();
  sc.armature = JointVector::Zero(5);
  EXPECT_EQ(scenario_refusal(sc), "test: vector sizes differ from the model's dof");
  sc = short_run();
  sc.effort_limit = JointVector::Constant(7, 100.0);
  EXPECT_EQ(scenario_refusal(sc), "test: vector sizes differ from the model's dof");
}

TEST(Boundary, InconsistentStepsAreRefused) {
  Scenario sc = short_run();
  sc.integration_step = 0.3e-3;  // does not divide 1 ms
  EXPECT_EQ(scenario_refusal(sc), "test: integration_step must divide control_period");
  sc = short_run();
  sc.horizon = kInf;
  EXPECT_EQ(scenario_refusal(sc), "test: step sizes and horizon must be finite and > 0");
  sc = short_run();
  sc.operators.control_period = 2e-3;
  EXPECT_EQ(scenario_refusal(sc),
            "test: operator step differs from control_period (the fractional operators of eq. "
            "(11) would run at the wrong rate)");
  sc = short_run();
  EXPECT_EQ(refusal_of<std::invalid_argument>(
                [&] { (void)simulate(sc, sc.gains, {.record = true, .decimation = -1}); }),
            "decimation: must be >= 0");
}

// A bank built for other gains must not run silently: the law checks size and orders.
TEST(Boundary, LawRefusesABankOfTheWrongSize) {
  const Gains g6 = short_run().gains;
  const OperatorBank bank5 =
      OperatorBank::build(Gains::uniform(5, 131.1, 155, 200, 0.106, 0.99), short_run().operators);
  EXPECT_EQ(refusal_of<std::invalid_argument>([&] { FopidLaw law(g6, bank5); }),
            "operator bank: built for 5 joints, the gains have 6");
}

TEST(Boundary, LawRefusesABankOfOtherOrders) {
  const Gains g = short_run().gains;
  Gains other = g;
  other.lambda(2) = 0.5;
  const OperatorBank lambda_bank = OperatorBank::build(other, short_run().operators);
  EXPECT_EQ(refusal_of<std::invalid_argument>([&] { FopidLaw law(g, lambda_bank); }),
            "operator bank: joint 3 integral order 0.500000 differs from lambda 0.106000");
  other = g;
  other.mu(5) = 0.5;
  const OperatorBank mu_bank = OperatorBank::build(other, short_run().operators);
  EXPECT_EQ(refusal_of<std::invalid_argument>([&] { FopidLaw law(g, mu_bank); }),
            "operator bank: joint 6 derivative order 0.500000 differs from mu 0.990000");
  Gains bad = g;
  bad.kp(0) = kNan;
  EXPECT_EQ(refusal_of<std::invalid_argument>(
                [&] { FopidLaw law(bad, OperatorBank::build(g, short_run().operators)); }),
            "kp: not finite");
  // simulate() does not use such a bank: it rebuilds, and the run equals the one without.
  const SimulationResult with = simulate(short_run(), g, {.operators = &mu_bank});
  const SimulationResult without = simulate(short_run(), g);
  EXPECT_EQ(with.metrics.cost, without.metrics.cost);
}

// Eq. (12) with armature a: τ = (M̂ + diag(a)) v + b̂ + F̂. Against the model's own terms, on
// the 6-joint (unrolled) path and on a 2-joint (runtime-size) model.
TEST(ComputedTorque, IsEquation12WithTheArmatureOnTheDiagonal) {
  for (const char* model : {"fanuc_m710ic70.urdf", "planar_2r.urdf"}) {
    const DynamicsPtr d = make_dynamics(std::string(FOPID_MODELS_DIR) + "/" + model);
    const int n = d->dof();
    JointVector q(n), qd(n), v(n), a(n);
    for (int i = 0; i < n; ++i) {
      q(i) = 0.3 * i - 0.4;
      qd(i) = 0.2 - 0.1 * i;
      v(i) = 1.5 - 0.7 * i;
      a(i) = 0.5 + 0.25 * i;
    }
    JointMatrix M;
    JointVector b, f;
    d->mass_and_bias(q, qd, M, b);
    d->friction(qd, 1e-2, f);
    ModelTerms terms;
    JointVector tau;
    computed_torque(*d, a, q, qd, v, 1e-2, terms, tau);
    const JointVector expected = (M * v + a.cwiseProduct(v) + b + f).eval();
    ASSERT_EQ(tau.size(), n) << model;
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(tau(i), expected(i), 1e-12 * (1.0 + std::abs(expected(i)))) << model << i;
      EXPECT_EQ(terms.mass(i, i), M(i, i) + a(i)) << model << i;
    }
    EXPECT_EQ(terms.bias, b) << model;
    // friction_scale < 0: no F̂.
    JointVector no_friction;
    computed_torque(*d, a, q, qd, v, -1.0, terms, no_friction);
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(tau(i) - no_friction(i), f(i), 1e-12 * (1.0 + std::abs(tau(i)))) << model << i;
    }
  }
}
