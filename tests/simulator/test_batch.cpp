// Batched simulation (fopid/batch_simulator.hpp): every lane's result against simulate()'s for
// the same candidate, on the paper scenario and a short one, with lanes of different (λ, μ) and
// one lane diverging, on every instruction set the processor runs; compaction (the survivors of
// a group in which most lanes diverge go on on a narrower set); the coverage predicate; the
// batched dynamics against the scalar call.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "fopid/batch_simulator.hpp"
#include "fopid/disturbance.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "sim_test_util.hpp"

using namespace fopid;

namespace {

// Every lane gives simulate()'s bits (docs/simulator.md, "Batched simulation"): the lane loop
// performs the scalar loop's operations in its order, and the generated dynamics compute sin and
// cos of a batch with the same code as of doubles (detail::sin_cos). check_all_archs prints the
// largest difference (0 on every comparison here, the 2R and the JIT-compiled 7-joint arm and the
// filters that amplify an ulp into the torque included; before the shared sin and cos: up to
// 6.2e-11 with D^μ of the signal e).
constexpr double kTolerance = 0.0;

Scenario paper() {
  LoadOptions options;
  options.models_dir = FOPID_MODELS_DIR;
  return load_scenario(std::string(FOPID_SOURCE_DIR) + "/scenarios/paper.yaml", options);
}

// Candidates of different orders (kernels of different sizes), one with kp < 0 (diverges).
std::vector<Gains> candidates(int dof, std::size_t count) {
  const double table[][5] = {
      {131.1, 155, 200, 0.106, 0.99}, {80, 40, 120, 0.5, 0.7}, {200, 250, 150, 0.3, 0.95},
      {-50, 10, 20, 0.9, 0.4},        {60, 20, 90, 0.8, 0.5},  {250, 100, 280, 0.05, 0.2},
      {120, 300, 60, 0.65, 0.85},     {30, 5, 40, 0.2, 0.6},   {150, 150, 150, 0.45, 0.3}};
  std::vector<Gains> out;
  for (std::size_t i = 0; i < count; ++i) {
    const double* g = table[i % 9];
    out.push_back(Gains::uniform(dof, g[0], g[1], g[2], g[3], g[4]));
  }
  return out;
}

double rel(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}
// Relative to the vector's scale (a joint's trajectory crosses zero).
double rel_vec(const JointVector& a, const JointVector& b) {
  const double scale = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), 1e-300});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

double g_worst = 0.0;  // largest difference of one check_all_archs, printed by it

void compare(const SimulationResult& batch, const SimulationResult& scalar, const char* what) {
  SCOPED_TRACE(what);
  const Metrics& a = batch.metrics;
  const Metrics& b = scalar.metrics;
  ASSERT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.divergence_reason, b.divergence_reason);
  EXPECT_EQ(a.divergence_time, b.divergence_time);
  EXPECT_EQ(batch.steps, scalar.steps);
  double worst = std::max({rel(a.itae, b.itae), rel(a.iae, b.iae), rel(a.ise, b.ise),
                           rel(a.cost, b.cost), rel(a.energy, b.energy)});
  worst = std::max(worst, rel_vec(a.torque_excess, b.torque_excess));
  worst = std::max(worst, rel_vec(a.max_abs_error, b.max_abs_error));
  EXPECT_EQ(a.settled, b.settled);
  EXPECT_EQ(a.saturated_time, b.saturated_time);
  ASSERT_EQ(batch.log.size(), scalar.log.size());
  for (std::size_t k = 0; k < batch.log.size(); ++k) {
    const LogRow& x = batch.log[k];
    const LogRow& y = scalar.log[k];
    ASSERT_EQ(x.t, y.t);
    worst =
        std::max({worst, rel_vec(x.q, y.q), rel_vec(x.qd, y.qd),
                  rel_vec(x.tau_applied, y.tau_applied), rel_vec(x.tau_commanded, y.tau_commanded),
                  rel_vec(x.q_measured, y.q_measured), rel_vec(x.qd_measured, y.qd_measured)});
  }
  EXPECT_LE(worst, kTolerance);
  g_worst = std::max(g_worst, worst);
}

void check_all_archs(const Scenario& sc, const std::vector<Gains>& gains, const char* name) {
  g_worst = 0.0;
  std::vector<SimulationResult> scalar;
  for (const Gains& g : gains) scalar.push_back(simulate(sc, g, {.record = true, .decimation = 1}));
  for (SimdArch arch : supported_simd_archs()) {
    const auto batch =
        simulate_batch(sc, gains, {.lanes = simd_lanes(arch), .record = true, .decimation = 1});
    ASSERT_EQ(batch.size(), gains.size());
    for (std::size_t i = 0; i < gains.size(); ++i) {
      const std::string what =
          std::string(name) + " " + std::string(to_string(arch)) + " lane " + std::to_string(i);
      compare(batch[i], scalar[i], what.c_str());
    }
  }
  std::printf("%s: lanes vs scalar runs, max relative difference %.3g\n", name, g_worst);
  int diverged = 0;
  for (const SimulationResult& r : scalar) diverged += r.metrics.diverged;
  EXPECT_GE(diverged, 1) << "a lane must diverge";
  EXPECT_LT(diverged, static_cast<int>(gains.size()));
}

// A candidate that leaves the error bound within the first tens of control steps (a huge
// negative kp: the saturated torque drives the error away), of orders (λ, μ) that give it a
// kernel size of its own.
Gains runaway(int dof, double lambda, double mu) {
  return Gains::uniform(dof, -1e7, 10, 20, lambda, mu);
}
Gains stable(int dof, int row) {
  return candidates(dof, 9)[static_cast<std::size_t>(row)];  // rows 0, 1, 2, 4 stay bounded
}

// Compaction: every lane's result against simulate()'s (with and without the log) on every
// instruction set, and the number of compactions each width gives the candidates' layout
// (`compactions(W)`), which shows the survivors did move. Returns the largest difference.
double check_compaction(const Scenario& sc, const std::vector<Gains>& gains, const char* name,
                        const std::function<int(int)>& compactions) {
  g_worst = 0.0;
  std::vector<SimulationResult> scalar, logged;
  for (const Gains& g : gains) {
    scalar.push_back(simulate(sc, g));
    logged.push_back(simulate(sc, g, {.record = true, .decimation = 1}));
  }
  for (SimdArch arch : supported_simd_archs()) {
    const int w = simd_lanes(arch);
    for (const bool record : {false, true}) {
      BatchStats stats;
      const auto batch = simulate_batch(
          sc, gains, {.lanes = w, .record = record, .decimation = record ? 1 : 0, .stats = &stats});
      EXPECT_EQ(batch.size(), gains.size());
      for (std::size_t i = 0; i < gains.size() && i < batch.size(); ++i) {
        const std::string what = std::string(name) + " " + std::string(to_string(arch)) +
                                 (record ? " logged" : "") + " lane " + std::to_string(i);
        compare(batch[i], record ? logged[i] : scalar[i], what.c_str());
      }
      EXPECT_EQ(stats.compactions, compactions(w)) << name << " " << to_string(arch);
    }
  }
  std::printf("%s: compacted lanes vs scalar runs, max relative difference %.3g\n", name, g_worst);
  return g_worst;
}

// Lanes with scalar dynamics (no SIMD kernel: each lane through the scalar call) against
// simulate(), on every instruction set: the same bits, metrics and every logged row.
void expect_bit_identical(const Scenario& sc, const std::vector<Gains>& gains) {
  for (SimdArch arch : supported_simd_archs()) {
    const auto batch = simulate_batch(sc, gains, {.lanes = simd_lanes(arch), .record = true});
    for (std::size_t i = 0; i < gains.size(); ++i) {
      SCOPED_TRACE(std::string(to_string(arch)) + " lane " + std::to_string(i));
      const SimulationResult s = simulate(sc, gains[i], {.record = true});
      EXPECT_EQ(batch[i].metrics.itae, s.metrics.itae);
      EXPECT_EQ(batch[i].metrics.cost, s.metrics.cost);
      EXPECT_EQ(batch[i].metrics.diverged, s.metrics.diverged);
      ASSERT_EQ(batch[i].log.size(), s.log.size());
      for (std::size_t k = 0; k < s.log.size(); ++k) {
        ASSERT_EQ(batch[i].log[k].q, s.log[k].q) << "row " << k;
        ASSERT_EQ(batch[i].log[k].tau_commanded, s.log[k].tau_commanded) << "row " << k;
        ASSERT_EQ(batch[i].log[k].qd_measured, s.log[k].qd_measured) << "row " << k;
      }
    }
  }
}

}  // namespace

TEST(BatchSimulator, PaperScenarioLanesEqualScalarRuns) {
  const Scenario sc = paper();
  // 9 candidates: a full group of the widest set plus a remainder group.
  check_all_archs(sc, candidates(sc.dof(), 9), "paper");
}

TEST(BatchSimulator, ShortScenarioWithFrictionLanesEqualScalarRuns) {
  // Friction in the plant and compensated, noise on two joints, a disturbance.
  const Scenario sc = test::scenario_from(
      test::base_yaml(1.0, "{plant: true, compensate: true, velocity_scale: 0.05}") +
      "armature: [1, 1, 0.5, 0.2, 0.2, 0.1]\n"
      "noise: [{joints: [1, 3], std: 0.002, start: 0.2, end: 0.6}]\n"
      "disturbances: [{type: pulse, start: 0.5, width: 0.02, torque: [100, 50, 20, 0, 0, 0]}]\n"
      "initial_offset: 0.05\ndivergence: {error_bound: 0.3, penalty: 1.0e6}\n");
  check_all_archs(sc, candidates(sc.dof(), 5), "short");
}

TEST(BatchSimulator, LanesAreBitIdenticalWithScalarDynamics) {
  // The templated dynamics have no SIMD kernel: the batch entry runs each lane through the
  // scalar call, so the lanes must give simulate()'s bits exactly (the loop itself performs
  // the same operations in the same order).
  const Scenario sc =
      test::scenario_from(test::base_yaml(0.5) +
                              "initial_offset: 0.05\nnoise: [{joints: [2], std: 0.002, start: 0.1, "
                              "end: 0.3}]\ndivergence: {error_bound: 0.2, penalty: 1.0e6}\n",
                          /*allow_generated=*/false);
  ASSERT_EQ(sc.model->info().implementation, "templated");
  const std::vector<Gains> gains = candidates(sc.dof(), 4);
  expect_bit_identical(sc, gains);
}

TEST(BatchSimulator, UnsupportedCandidatesTakeTheScalarPathInTheSameCall) {
  const Scenario sc = test::scenario_from(test::base_yaml(0.3));
  std::vector<Gains> gains = candidates(sc.dof(), 4);
  gains[1].lambda(2) = 0.4;  // per-joint orders
  gains[2].mu(4) = 0.35;     // per-joint orders
  const OperatorBank b1 = OperatorBank::build(gains[1], sc.operators);
  const OperatorBank b2 = OperatorBank::build(gains[2], sc.operators);
  const OperatorBank b0 = OperatorBank::build(gains[0], sc.operators);
  EXPECT_TRUE(batch_supported(sc, gains[0], b0));
  EXPECT_FALSE(batch_supported(sc, gains[1], b1));
  EXPECT_FALSE(batch_supported(sc, gains[2], b2));
  const auto batch = simulate_batch(sc, gains);
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const SimulationResult s = simulate(sc, gains[i]);
    if (i == 1 || i == 2) {
      EXPECT_EQ(batch[i].metrics.itae, s.metrics.itae);  // the scalar run itself
    } else {
      EXPECT_LE(rel(batch[i].metrics.itae, s.metrics.itae), kTolerance);
    }
  }
}

// The integer PID's operators on lanes: λ = 1 (the trapezoidal integral) and μ = 1 (ė itself),
// alone and mixed with fractional ones in one call (a group runs one form per term, so the call
// sorts the candidates into groups by form), one of them diverging.
TEST(BatchSimulator, IntegerOrdersRunOnLanes) {
  const Scenario sc = paper();
  std::vector<Gains> gains;
  const double table[][5] = {
      {131.1, 155, 200, 1.0, 1.0}, {80, 40, 120, 1.0, 1.0}, {200, 250, 150, 1.0, 1.0},
      {-50, 10, 20, 1.0, 1.0},     {60, 20, 90, 1.0, 0.5},  {250, 100, 280, 1.0, 0.8},
      {120, 300, 60, 0.65, 1.0},   {30, 5, 40, 0.2, 1.0},   {150, 150, 150, 0.45, 0.3},
      {90, 60, 110, 1.0, 1.0},     {40, 80, 200, 0.3, 1.0}, {70, 90, 100, 1.0, 0.6}};
  for (const auto& g : table)
    gains.push_back(Gains::uniform(sc.dof(), g[0], g[1], g[2], g[3], g[4]));
  for (const Gains& g : gains) {
    EXPECT_TRUE(batch_supported(sc, g, OperatorBank::build(g, sc.operators)));
  }
  check_all_archs(sc, gains, "integer orders");
}

TEST(BatchSimulator, CoverageRefusesOtherMethods) {
  Scenario direct = test::scenario_from(test::base_yaml(0.1));
  direct.operators.method = Method::kDirect;
  const OperatorBank db = OperatorBank::build(direct.gains, direct.operators);
  EXPECT_FALSE(batch_supported(direct, direct.gains, db));
  // Such candidates still run through simulate_batch (scalar), exactly.
  const auto r = simulate_batch(direct, std::vector<Gains>{direct.gains, direct.gains});
  EXPECT_EQ(r[1].metrics.itae, simulate(direct, direct.gains).metrics.itae);
  // What needs conditioning of its input or output is not on lanes: D^μ of the signal e by an
  // Oustaloup filter (its initial value subtracted) or as a Riemann–Liouville derivative (the
  // x_0 t^-μ term added), and an Oustaloup D^μ of order above 1 from ė (the initial value
  // subtracted).
  for (const Method method : {Method::kOustaloup, Method::kSoe}) {
    Scenario signal = test::scenario_from(test::base_yaml(0.1));
    signal.operators.derivative_input = DerivativeInput::kSignal;
    signal.operators.method = method;
    if (method == Method::kSoe) signal.operators.definition = Definition::kRiemannLiouville;
    EXPECT_FALSE(
        batch_supported(signal, signal.gains, OperatorBank::build(signal.gains, signal.operators)))
        << to_string(method);
  }
  Scenario high = test::scenario_from(test::base_yaml(0.1));
  high.operators.method = Method::kOustaloup;
  const Gains above_one = Gains::uniform(high.dof(), 100, 50, 80, 0.5, 1.3);
  EXPECT_FALSE(batch_supported(high, above_one, OperatorBank::build(above_one, high.operators)));
}

// D^μ of the signal e itself (operator.derivative_input: signal, Caputo) on lanes: the soe L1
// quadrature for μ < 1 and the backward difference for μ = 1 (the integer PID's derivative on
// e), mixed in one call with λ = 1 and fractional integrals; every instruction set, one lane
// diverging; the same bits as simulate() with the templated dynamics; compaction.
TEST(BatchSimulator, SignalDerivativeRunsOnLanes) {
  Scenario sc = paper();
  sc.operators.derivative_input = DerivativeInput::kSignal;
  std::vector<Gains> gains = candidates(sc.dof(), 9);
  // Two of each pair of forms (a group of one runs simulate() itself).
  const double integer[][5] = {{131.1, 155, 200, 1.0, 1.0}, {80, 40, 120, 1.0, 1.0},
                               {90, 60, 110, 0.4, 1.0},     {40, 80, 200, 0.3, 1.0},
                               {70, 90, 100, 1.0, 0.6},     {60, 20, 90, 1.0, 0.5}};
  for (const auto& g : integer) {
    gains.push_back(Gains::uniform(sc.dof(), g[0], g[1], g[2], g[3], g[4]));
  }
  for (const Gains& g : gains) {
    EXPECT_TRUE(batch_supported(sc, g, OperatorBank::build(g, sc.operators)));
  }
  check_all_archs(sc, gains, "signal derivative");

  Scenario templated = test::scenario_from(
      test::base_yaml(0.5) +
          "initial_offset: 0.05\nnoise: [{joints: [2], std: 0.002, start: 0.1, end: 0.3}]\n"
          "divergence: {error_bound: 0.2, penalty: 1.0e6}\n",
      /*allow_generated=*/false);
  templated.operators.derivative_input = DerivativeInput::kSignal;
  std::vector<Gains> few = candidates(templated.dof(), 4);
  for (const auto& g : integer) {
    few.push_back(Gains::uniform(templated.dof(), g[0], g[1], g[2], g[3], g[4]));
  }
  expect_bit_identical(templated, few);

  const int n = sc.dof();
  const std::vector<Gains> dying = {
      stable(n, 0), runaway(n, 0.3, 0.7), runaway(n, 0.9, 0.2), runaway(n, 0.05, 0.95),
      stable(n, 1), runaway(n, 0.6, 0.4), runaway(n, 0.5, 0.5), stable(n, 4)};
  check_compaction(sc, dying, "signal derivative, 5 of 8 diverging", [](int w) {
    return w == 8 ? 1 : w == 4 ? 2 : 0;
  });
}

// The Oustaloup methods' IIR cascades on lanes (each lane its own (λ, μ), so its own
// coefficients; the integer orders of the table's candidates none here): the paper scenario with
// each method, every instruction set, one lane diverging; with the templated dynamics the same
// bits as simulate(); and compaction, the cascades' state crossing to the narrower set.
TEST(BatchSimulator, OustaloupMethodsRunOnLanes) {
  for (const Method method : {Method::kOustaloup, Method::kRefinedOustaloup}) {
    const std::string name(to_string(method));
    Scenario sc = paper();
    sc.operators.method = method;
    const std::vector<Gains> gains = candidates(sc.dof(), 9);
    for (const Gains& g : gains) {
      EXPECT_TRUE(batch_supported(sc, g, OperatorBank::build(g, sc.operators))) << name;
    }
    check_all_archs(sc, gains, name.c_str());

    Scenario templated = test::scenario_from(
        test::base_yaml(0.5) +
            "initial_offset: 0.05\nnoise: [{joints: [2], std: 0.002, start: 0.1, end: 0.3}]\n"
            "divergence: {error_bound: 0.2, penalty: 1.0e6}\n",
        /*allow_generated=*/false);
    templated.operators.method = method;
    expect_bit_identical(templated, candidates(templated.dof(), 4));

    const int n = sc.dof();
    const std::vector<Gains> dying = {
        stable(n, 0), runaway(n, 0.3, 0.7), runaway(n, 0.9, 0.2), runaway(n, 0.05, 0.95),
        stable(n, 1), runaway(n, 0.6, 0.4), runaway(n, 0.5, 0.5), stable(n, 4)};
    check_compaction(sc, dying, (name + ", 5 of 8 diverging").c_str(), [](int w) {
      return w == 8 ? 1 : w == 4 ? 2 : 0;
    });
  }
}

// A 7-joint arm (models/arm_7dof.urdf) on a short rest-to-rest move with torque limits that the
// larger gains hit; `allow_generated` false: the templated algorithms.
Scenario seven_joints(bool allow_generated) {
  LoadOptions options;
  options.models_dir = FOPID_MODELS_DIR;
  options.dynamics.allow_generated = allow_generated;
  const std::string yaml = R"(name: seven_joints
model: arm_7dof.urdf
trajectory:
  q_init: [0.0, 0.2, 0.0, -0.5, 0.0, 0.3, 0.0]
  q_fin: [0.6, 0.5, -0.4, -0.1, 0.3, 0.6, 0.5]
  duration: 0.8
initial_offset: 0.03
horizon: 1.0
control_period: 0.001
integration_step: 0.001
limits:
  effort: [40, 40, 30, 30, 10, 10, 5]
gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}
operator: {method: soe, definition: caputo, derivative_input: velocity}
friction: {plant: true, compensate: true, velocity_scale: 0.05}
armature: [0.1, 0.1, 0.05, 0.05, 0.02, 0.02, 0.01]
noise: [{joints: [1, 5], std: 0.001, start: 0.2, end: 0.5}]
seed: 7
divergence: {error_bound: 1.0, penalty: 1.0e6}
)";
  return parse_scenario(yaml, "seven_joints.yaml", FOPID_MODELS_DIR, options);
}

// Any number of joints runs on lanes (the loop unrolled for 6 and 7, sized at run time otherwise,
// as simulate()'s): the planar 2R arm (compiled in, with SIMD kernels) and the 7-joint arm
// (JIT-compiled, with the JIT's SIMD kernels), lanes against simulate() with the log, on every
// instruction set, with compaction.
TEST(BatchSimulator, OtherNumbersOfJointsRunOnLanes) {
  LoadOptions options;
  options.models_dir = FOPID_MODELS_DIR;
  const Scenario two =
      load_scenario(std::string(FOPID_SOURCE_DIR) + "/scenarios/tune_quick.yaml", options);
  const Scenario seven = seven_joints(true);
  ASSERT_EQ(two.dof(), 2);
  ASSERT_EQ(seven.dof(), 7);
  for (const Scenario* sc : {&two, &seven}) {
    for (SimdArch arch : supported_simd_archs()) {
      EXPECT_TRUE(sc->model->has_batch_kernel(arch)) << sc->name << " " << to_string(arch);
    }
    for (const Gains& g : candidates(sc->dof(), 9)) {
      EXPECT_TRUE(batch_supported(*sc, g, OperatorBank::build(g, sc->operators)));
    }
  }
  check_all_archs(two, candidates(2, 9), "2 joints");
  check_all_archs(seven, candidates(7, 9), "7 joints");
  // 4 of 8 diverging early: 8 lanes compact once (to 4), 4 lanes twice (each group of 4 holds
  // two of them, to 2), 2 lanes never (no narrower set); the survivors' results are still
  // simulate()'s.
  std::vector<Gains> gains = {stable(7, 0),         runaway(7, 0.3, 0.5), stable(7, 1),
                              runaway(7, 0.7, 0.2), stable(7, 2),         stable(7, 4),
                              runaway(7, 0.5, 0.9), runaway(7, 0.2, 0.6)};
  check_compaction(seven, gains, "7 joints, half diverging",
                   [](int w) { return w == 8 ? 1 : (w == 4 ? 2 : 0); });
}

// The templated 7-joint dynamics have no SIMD kernel: lane by lane through the scalar call, so
// the lanes give simulate()'s bits exactly for a size the loop does not unroll.
TEST(BatchSimulator, SevenJointLanesAreBitIdenticalWithScalarDynamics) {
  const Scenario sc = seven_joints(false);
  ASSERT_EQ(sc.model->info().implementation, "templated");
  const std::vector<Gains> gains = candidates(sc.dof(), 5);
  expect_bit_identical(sc, gains);
}

TEST(BatchSimulator, BadLanesAndSizesAreRefused) {
  const Scenario sc = test::scenario_from(test::base_yaml(0.1));
  const std::vector<Gains> gains = candidates(sc.dof(), 2);
  EXPECT_THROW(simulate_batch(sc, gains, {.lanes = 3}), std::invalid_argument);
  std::vector<Gains> bad = gains;
  bad[1].kp.resize(2);
  EXPECT_THROW(simulate_batch(sc, bad), std::invalid_argument);
  const OperatorBank* one[] = {nullptr};
  EXPECT_THROW(simulate_batch(sc, gains, {.operators = one}), std::invalid_argument);
  EXPECT_TRUE(simulate_batch(sc, std::vector<Gains>{}).empty());
}

TEST(BatchDynamics, SimdKernelsMatchTheScalarCall) {
  const Scenario sc = paper();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst = 0.0;
  for (SimdArch arch : supported_simd_archs()) {
    const int w = simd_lanes(arch);
    std::vector<double> q(6 * w), qd(6 * w), M(36 * w), b(6 * w);
    for (int trial = 0; trial < 200; ++trial) {
      for (int k = 0; k < 6 * w; ++k) {
        q[k] = u(rng);
        qd[k] = u(rng);
      }
      // Every 10th trial, one angle of one lane beyond 1e5 rad: that lane's sin and cos come
      // from libm, in the batch as in the scalar call.
      if (trial % 10 == 0) q[(trial / 10 % 6) * w + trial / 10 % w] = 4e5 * u(rng);
      sc.model->mass_and_bias_batch(arch, q.data(), qd.data(), M.data(), b.data());
      for (int l = 0; l < w; ++l) {
        JointVector ql(6), qdl(6), bl;
        JointMatrix Ml;
        for (int i = 0; i < 6; ++i) {
          ql(i) = q[i * w + l];
          qdl(i) = qd[i * w + l];
        }
        sc.model->mass_and_bias(ql, qdl, Ml, bl);
        for (int i = 0; i < 6; ++i) {
          worst = std::max(worst, std::abs(b[i * w + l] - bl(i)) / bl.cwiseAbs().maxCoeff());
          for (int j = 0; j < 6; ++j) {
            worst = std::max(
                worst, std::abs(M[(i * 6 + j) * w + l] - Ml(i, j)) / Ml.cwiseAbs().maxCoeff());
          }
        }
      }
    }
  }
  std::printf("batched M, b vs scalar: max relative difference %.3g\n", worst);
  EXPECT_EQ(worst, 0.0) << "the same bits: sin and cos are the same code on batches and doubles";
}

// Anti-windup and a differentiated velocity measurement run on the scalar loop, through
// simulate_batch: the results are simulate()'s exactly.
// Anti-windup runs on lanes: both methods, with candidates that saturate (joint 2 from 1.2 s),
// one diverging, every instruction set, with the log; with the templated dynamics the lanes
// give simulate()'s bits; and 4 of 8 diverging early, with compaction (the lanes' last clamp
// crosses to the narrower set with them).
TEST(BatchSimulator, AntiWindupRunsOnLanes) {
  for (const AntiWindupMethod method :
       {AntiWindupMethod::kConditional, AntiWindupMethod::kBackCalculation}) {
    Scenario windup = paper();
    windup.horizon = 2.0;
    windup.anti_windup.method = method;
    windup.anti_windup.tracking_time = 0.1;
    const std::vector<Gains> gains = candidates(windup.dof(), 9);
    for (const Gains& g : gains) {
      EXPECT_TRUE(batch_supported(windup, g, OperatorBank::build(g, windup.operators)));
    }
    const std::string name = std::string("anti-windup ") + std::string(to_string(method));
    check_all_archs(windup, gains, name.c_str());
    // The clamp does act: the same candidates without anti-windup end elsewhere.
    Scenario plain = windup;
    plain.anti_windup = {};
    EXPECT_NE(simulate(windup, gains[0]).metrics.itae, simulate(plain, gains[0]).metrics.itae);
    const int n = windup.dof();
    const std::vector<Gains> dying = {
        stable(n, 0), runaway(n, 0.3, 0.7),   stable(n, 1), runaway(n, 0.9, 0.2),
        stable(n, 2), runaway(n, 0.05, 0.95), stable(n, 4), runaway(n, 0.6, 0.4)};
    check_compaction(windup, dying, (name + ", half diverging").c_str(),
                     [](int w) { return w == 8 ? 1 : (w == 4 ? 2 : 0); });
  }
  Scenario templated = test::scenario_from(test::base_yaml(1.5), /*allow_generated=*/false);
  templated.anti_windup.method = AntiWindupMethod::kBackCalculation;
  templated.anti_windup.tracking_time = 0.05;
  expect_bit_identical(templated, candidates(templated.dof(), 4));
}

// Differentiated velocity measurements run on lanes (VelocitySensor's filter): two joints of
// three noisy ones differentiated, every instruction set with the log (q̇_m compared too);
// compaction, 4 of 8 diverging; the templated dynamics bit for bit.
TEST(BatchSimulator, DifferentiatedVelocityRunsOnLanes) {
  const std::string noise =
      "noise: [{joints: [1, 3], std: 0.0005, start: 0.1, end: 0.4, velocity: differentiated},\n"
      "        {joints: [5], std: 0.001, start: 0.2, velocity: clean}]\n"
      "initial_offset: 0.05\ndivergence: {error_bound: 0.3, penalty: 1.0e6}\n";
  Scenario sensed = test::scenario_from(test::base_yaml(1.0) + noise);
  ASSERT_EQ(VelocitySensor(sensed.noise, sensed.dof(), sensed.control_period).filters().size(), 2u);
  const std::vector<Gains> gains = candidates(sensed.dof(), 9);
  for (const Gains& g : gains) {
    EXPECT_TRUE(batch_supported(sensed, g, OperatorBank::build(g, sensed.operators)));
  }
  check_all_archs(sensed, gains, "differentiated velocity");
  const int n = sensed.dof();
  const std::vector<Gains> dying = {
      stable(n, 0), runaway(n, 0.3, 0.7),   stable(n, 1), runaway(n, 0.9, 0.2),
      stable(n, 2), runaway(n, 0.05, 0.95), stable(n, 4), runaway(n, 0.6, 0.4)};
  check_compaction(sensed, dying, "differentiated velocity, half diverging",
                   [](int w) { return w == 8 ? 1 : (w == 4 ? 2 : 0); });
  const Scenario templated =
      test::scenario_from(test::base_yaml(0.5) + noise, /*allow_generated=*/false);
  // The filter acts: joint 1's measured velocity is not the true one.
  const SimulationResult probe = simulate(templated, gains[0], {.record = true, .decimation = 1});
  int filtered = 0;
  for (const LogRow& row : probe.log) filtered += row.qd_measured(0) != row.qd(0);
  EXPECT_GT(filtered, 100);
  expect_bit_identical(templated, gains);
}

// 5 of 8 lanes diverge within the first control steps: the 3 survivors go on in a group of 4
// (AVX2, one padding lane); in groups of 4 (lanes 0-3, 4-7) 1 and 2 survive and go on in
// groups of 2 (SSE2). The paper scenario's noise (5-7 s) comes after the compaction, so the
// noise stream goes on across it.
TEST(BatchSimulator, SurvivorsOfEarlyDivergenceMoveToANarrowerSet) {
  const Scenario sc = paper();
  const int n = sc.dof();
  const std::vector<Gains> gains = {
      stable(n, 0), runaway(n, 0.3, 0.7), runaway(n, 0.9, 0.2), runaway(n, 0.05, 0.95),
      stable(n, 1), runaway(n, 0.6, 0.4), runaway(n, 0.5, 0.5), stable(n, 4)};
  for (const std::size_t i : {1, 2, 3, 5, 6}) {
    const SimulationResult r = simulate(sc, gains[i]);
    ASSERT_TRUE(r.metrics.diverged) << i;
    EXPECT_LT(r.metrics.divergence_time, 0.05) << i;
  }
  check_compaction(sc, gains, "5 of 8 diverging", [](int w) {
    return w == 8 ? 1 : w == 4 ? 2 : 0;
  });
}

// A group of 4 in which 3 lanes diverge early: the survivor goes on in a group of 2 (SSE2,
// one padding lane), also when 8 lanes were asked for (4 candidates run on AVX2).
TEST(BatchSimulator, LastSurvivorOfAGroupOfFourMovesToSse2) {
  const Scenario sc = paper();
  const int n = sc.dof();
  const std::vector<Gains> gains = {runaway(n, 0.3, 0.7), stable(n, 2), runaway(n, 0.9, 0.2),
                                    runaway(n, 0.05, 0.95)};
  check_compaction(sc, gains, "3 of 4 diverging", [](int w) { return w >= 4 ? 1 : 0; });
}

// Two waves of divergence, during the sensor noise: 4 of 8 lanes within the first steps, 2 more
// later; with 8 lanes the group goes 8 → 4 → 2 (two compactions), in groups of 4 each group
// goes 4 → 2 after the first wave. With the templated dynamics (each lane through the scalar
// mass_and_bias) the lanes must give simulate()'s bits exactly, before and after each move.
TEST(BatchSimulator, LanesDyingInTwoWavesCompactTwice) {
  for (const bool generated : {true, false}) {
    const Scenario sc = test::scenario_from(
        test::base_yaml(1.0, "{plant: true, compensate: true, velocity_scale: 0.05}") +
            "armature: [1, 1, 0.5, 0.2, 0.2, 0.1]\n"
            "noise: [{joints: [1, 3], std: 0.002, start: 0.0, end: 1.0}]\n"
            "disturbances: [{type: pulse, start: 0.5, width: 0.02, torque: [100, 50, 20, 0, 0, "
            "0]}]\n"
            "initial_offset: 0.05\ndivergence: {error_bound: 0.3, penalty: 1.0e6}\n",
        generated);
    const int n = sc.dof();
    // kp < 0 with these kd: |e| reaches the bound (0.3) after some 0.3 s.
    const Gains late = Gains::uniform(n, -500, 10, 200, 0.35, 0.65);
    const Gains later = Gains::uniform(n, -100, 10, 20, 0.9, 0.4);
    const std::vector<Gains> gains = {runaway(n, 0.3, 0.7), stable(n, 0),           late,
                                      runaway(n, 0.9, 0.2), runaway(n, 0.05, 0.95), later,
                                      stable(n, 4),         runaway(n, 0.6, 0.4)};
    double first_wave = 0.0, second_wave = 1e9;
    for (const std::size_t i : {0, 3, 4, 7}) {
      const SimulationResult r = simulate(sc, gains[i]);
      ASSERT_TRUE(r.metrics.diverged) << i;
      first_wave = std::max(first_wave, r.metrics.divergence_time);
    }
    for (const std::size_t i : {2, 5}) {
      const SimulationResult r = simulate(sc, gains[i]);
      ASSERT_TRUE(r.metrics.diverged) << i;
      second_wave = std::min(second_wave, r.metrics.divergence_time);
    }
    EXPECT_LT(first_wave, 0.05);
    EXPECT_GT(second_wave, first_wave + 0.05);
    EXPECT_LT(second_wave, 0.9);
    for (const std::size_t i : {1, 6}) {
      EXPECT_FALSE(simulate(sc, gains[i]).metrics.diverged) << i;
    }
    const double worst =
        check_compaction(sc, gains, generated ? "two waves" : "two waves, templated",
                         [](int w) { return w >= 4 ? 2 : 0; });
    if (!generated) {
      EXPECT_EQ(worst, 0.0) << "the scalar dynamics in the lanes: the same bits";
    }
  }
}
