// Dynamics registry and adaptors, reference, saturation, reproducibility, disturbance
// rejection, divergence, feasibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <thread>

#include "../common/scratch_dir.hpp"
#include "fopid/cli.hpp"
#include "fopid/disturbance.hpp"
#include "fopid/dynamics.hpp"
#include "fopid/models.hpp"
#include "fopid/simulator.hpp"
#include "fopid/trajectory.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"
#include "sim_test_util.hpp"

namespace fs = std::filesystem;
using namespace fopid;

namespace {

fs::path scratch(const std::string& name) {
  return fopid_test::scratch_dir("sim_" + name);
}

}  // namespace

// FOPID_COMPILED_MODELS (a CMake list, passed as "a,b") names the models compiled in: each is
// registered under its stem and the SHA-256 of its file, and nothing else is.
TEST(Registry, TheConfiguredModelsAreCompiledInWithTheirHash) {
  std::vector<std::string> stems;
  std::stringstream list(FOPID_COMPILED_MODELS);
  for (std::string stem; std::getline(list, stem, ',');) stems.push_back(stem);
  ASSERT_FALSE(stems.empty());
  for (const std::string& stem : stems) {
    const fs::path urdf = fs::path(FOPID_MODELS_DIR) / (stem + ".urdf");
    const std::string sha = rdyn::sha256_hex(rdyn::read_file(urdf));
    bool found = false;
    for (const CompiledModel& m : compiled_models()) {
      found = found || (stem == m.stem && sha == m.sha256);
    }
    EXPECT_TRUE(found) << urdf;
    EXPECT_EQ(make_dynamics(urdf)->info().implementation, "generated") << urdf;
  }
  EXPECT_EQ(compiled_models().size(), stems.size());
  // A model of models/ that is not in the list takes the templated path with the JIT off.
  const fs::path other = fs::path(FOPID_MODELS_DIR) / "arm_7dof.urdf";
  if (std::find(stems.begin(), stems.end(), "arm_7dof") == stems.end()) {
    EXPECT_EQ(make_dynamics(other, {.jit = JitMode::off})->info().implementation, "templated");
  }
}

TEST(Registry, ChangedFileFallsBackToTemplatedWithANote) {
  const fs::path dir = scratch("changed");
  std::string text = rdyn::read_file(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf");
  text += "\n<!-- changed -->\n";
  rdyn::write_file_atomically(dir / "planar_2r.urdf", text);
  std::ostringstream notes;
  const DynamicsPtr d =
      make_dynamics(dir / "planar_2r.urdf", {.notes = &notes, .jit = JitMode::off});
  EXPECT_EQ(d->info().implementation, "templated");
  EXPECT_NE(notes.str().find("faster"), std::string::npos);
}

TEST(Dynamics, GeneratedAndTemplatedAgreeOnEveryModel) {
  for (const auto& entry : fs::directory_iterator(FOPID_MODELS_DIR)) {
    if (entry.path().extension() != ".urdf") continue;
    const DynamicsPtr gen = make_dynamics(entry.path());
    const DynamicsPtr tpl = make_templated_dynamics(rdyn::load_chain(entry.path()));
    const int n = gen->dof();
    ASSERT_EQ(tpl->dof(), n);
    JointVector q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q(i) = 0.3 * i - 0.7;
      qd(i) = 0.2 - 0.15 * i;
      qdd(i) = 0.5 * std::sin(i);
    }
    JointMatrix Mg, Mt;
    JointVector bg, bt, tg, tt;
    gen->mass_and_bias(q, qd, Mg, bg);
    tpl->mass_and_bias(q, qd, Mt, bt);
    gen->inverse_dynamics(q, qd, qdd, tg);
    tpl->inverse_dynamics(q, qd, qdd, tt);
    EXPECT_LT((Mg - Mt).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + Mt.cwiseAbs().maxCoeff()));
    EXPECT_LT((bg - bt).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + bt.cwiseAbs().maxCoeff()));
    EXPECT_LT((tg - tt).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + tt.cwiseAbs().maxCoeff()));
    EXPECT_EQ(gen->info().joint_names, tpl->info().joint_names);
    EXPECT_EQ(gen->info().effort_limit, tpl->info().effort_limit);
  }
}

TEST(Dynamics, GeneratedAndTemplatedSimulationsAgree) {
  const std::string yaml =
      test::base_yaml(10.0, "{plant: true, compensate: true, velocity_scale: 0.05}") +
      "initial_offset: 0.1\n"
      "armature: [2, 2, 2, 0.5, 0.5, 0.5]\n"
      "disturbances:\n  - {type: pulse, start: 5, width: 0.05, torque: [200, "
      "160, 100, 0, 0, 0]}\n";
  const Scenario gen = test::scenario_from(yaml);
  const Scenario tpl = test::scenario_from(yaml, /*allow_generated=*/false);
  ASSERT_EQ(gen.model->info().implementation, "generated");
  ASSERT_EQ(tpl.model->info().implementation, "templated");
  const SimulationResult a = simulate(gen, gen.gains, {.record = true, .decimation = 1});
  const SimulationResult b = simulate(tpl, tpl.gains, {.record = true, .decimation = 1});
  ASSERT_EQ(a.log.size(), b.log.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    worst = std::max(worst, (a.log[k].q - b.log[k].q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(a.metrics.itae, b.metrics.itae, 1e-9 * a.metrics.itae);
  EXPECT_FALSE(a.metrics.diverged);
}

TEST(Reference, QuinticOfEquation24) {
  const JointVector a = JointVector::Constant(2, -1.0), b = JointVector::Constant(2, 3.0);
  const Reference ref = Reference::quintic(a, b, 10.0);
  ReferenceSample s;
  ref.evaluate(0.0, s);
  EXPECT_EQ(s.position, a);
  EXPECT_EQ(s.velocity.norm(), 0.0);
  ref.evaluate(5.0, s);
  EXPECT_NEAR(s.position(0), 1.0, 1e-15);               // p(1/2) = 1/2
  EXPECT_NEAR(s.velocity(0), 4.0 * 1.875 / 10, 1e-14);  // p'(1/2) = 15/8
  EXPECT_NEAR(s.acceleration(0), 0.0, 1e-14);
  ref.evaluate(10.0, s);
  EXPECT_EQ(s.position, b);
  ref.evaluate(12.0, s);  // held
  EXPECT_EQ(s.position, b);
  EXPECT_EQ(s.velocity.norm(), 0.0);
  // Numerical derivatives match.
  ReferenceSample p, m;
  ref.evaluate(3.0 + 1e-5, p);
  ref.evaluate(3.0 - 1e-5, m);
  ref.evaluate(3.0, s);
  EXPECT_NEAR((p.position(0) - m.position(0)) / 2e-5, s.velocity(0), 1e-8);
  EXPECT_NEAR((p.velocity(0) - m.velocity(0)) / 2e-5, s.acceleration(0), 1e-8);
}

TEST(Reference, MultiPointPathIsRestToRest) {
  const JointVector q0 = JointVector::Zero(1);
  const Reference ref = Reference::path(
      q0, {{JointVector::Constant(1, 1.0), 2.0}, {JointVector::Constant(1, -0.5), 1.0}});
  EXPECT_DOUBLE_EQ(ref.duration(), 3.0);
  ReferenceSample s;
  ref.evaluate(2.0, s);
  EXPECT_DOUBLE_EQ(s.position(0), 1.0);
  EXPECT_NEAR(s.velocity(0), 0.0, 1e-15);
  ref.evaluate(2.5, s);
  EXPECT_NEAR(s.position(0), 0.25, 1e-15);
  EXPECT_DOUBLE_EQ(ref.travel()(0), 1.5);
}

TEST(Simulator, AppliedTorqueNeverExceedsLimits) {
  const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  const SimulationResult r = simulate(sc, sc.gains, {.record = true, .decimation = 1});
  ASSERT_GT(r.log.size(), 100u);
  bool saturated = false;
  for (const LogRow& row : r.log) {
    for (int i = 0; i < sc.dof(); ++i) {
      ASSERT_LE(std::abs(row.tau_applied(i)), sc.effort_limit(i)) << "t = " << row.t;
      saturated = saturated || std::abs(row.tau_commanded(i)) > sc.effort_limit(i);
    }
  }
  EXPECT_TRUE(saturated);  // joint 2 cannot hold q_fin (eq. (23))
  EXPECT_GT(r.metrics.saturated_time(1), 0.1);
  EXPECT_LE(r.metrics.peak_torque_applied(1), 800.0);
}

// The exact torque-excess metric against the every-step log: Σ_k h max(0, |τ_cmd| − L) / L over
// the control steps k = 0 .. N−1 (the command logged at t_N is not applied within the horizon).
TEST(Metrics, TorqueExcessIsTheExactIntegralOfTheLog) {
  const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  const SimulationResult r = simulate(sc, sc.gains, {.record = true, .decimation = 1});
  const std::size_t steps = static_cast<std::size_t>(r.steps);
  ASSERT_EQ(r.log.size(), steps + 1);
  ASSERT_EQ(r.metrics.torque_excess.size(), sc.dof());
  for (int i = 0; i < sc.dof(); ++i) {
    const double limit = sc.effort_limit(i);
    double excess = 0.0;
    for (std::size_t k = 0; k < steps; ++k) {
      const double over = std::abs(r.log[k].tau_commanded(i)) - limit;
      if (over > 0.0) excess += sc.control_period * (over / limit);
    }
    EXPECT_DOUBLE_EQ(r.metrics.torque_excess(i), excess) << "joint " << i + 1;
    EXPECT_EQ(r.metrics.torque_excess(i) > 0.0, r.metrics.saturated_time(i) > 0.0);
  }
  EXPECT_GT(r.metrics.torque_excess(1), 0.0);  // joint 2 cannot hold q_fin
  // Without limits nothing is in excess.
  Scenario unlimited = sc;
  unlimited.effort_limit.setConstant(std::numeric_limits<double>::infinity());
  EXPECT_EQ(simulate(unlimited, sc.gains).metrics.torque_excess.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Simulator, SameSeedSameBytes) {
  const fs::path paper = fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml";
  const fs::path a = scratch("seed_a"), b = scratch("seed_b");
  std::ostringstream out, err;
  ASSERT_EQ(run_simulate({.scenario = paper, .out_dir = a}, out, err), 0) << err.str();
  ASSERT_EQ(run_simulate({.scenario = paper, .out_dir = b}, out, err), 0) << err.str();
  for (const char* f : {"trajectory.csv", "summary.json"}) {
    EXPECT_EQ(rdyn::read_file(a / f), rdyn::read_file(b / f)) << f;
  }
  // A different seed changes the noisy run.
  const Scenario sc = load_scenario(paper);
  Scenario other = sc;
  other.seed = sc.seed + 1;
  EXPECT_NE(simulate(sc, sc.gains).metrics.itae, simulate(other, sc.gains).metrics.itae);
}

TEST(Noise, BoxMullerStatisticsAndBandLimitedStd) {
  NormalStream normal(42);
  double sum = 0.0, sq = 0.0;
  const int count = 200000;
  for (int i = 0; i < count; ++i) {
    const double x = normal.next();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / count, 0.0, 0.01);
  EXPECT_NEAR(sq / count, 1.0, 0.01);
  // Band-limited noise keeps the stated stationary standard deviation.
  SensorNoise spec{.joints = {0},
                   .std_dev = JointVector::Constant(1, 0.01),
                   .start = 0.0,
                   .end = 1000.0,
                   .cutoff_hz = 20.0};
  NoiseGenerator generator({spec}, 1, 1e-3, 7);
  double s2 = 0.0;
  for (long k = 0; k < count; ++k) {
    JointVector q = JointVector::Zero(1);
    generator.add(k, q);
    s2 += q(0) * q(0);
  }
  EXPECT_NEAR(std::sqrt(s2 / count), 0.01, 0.0008);
}

// With a perfect model and no saturation, a pulse on joint 1 deflects the arm and the
// controller brings the error back under 1e-3 rad within 1 s of the pulse's end.
TEST(Simulator, PulseDisturbanceIsRejected) {
  const std::string yaml = test::base_yaml(8.0) +
                           "limits: {effort: 1.0e6}\n"
                           "disturbances:\n  - {type: pulse, start: 5.0, width: 0.05, torque: "
                           "[300, 300, 200, 0, 0, 0]}\n";
  const Scenario sc = test::scenario_from(yaml);
  const SimulationResult r = simulate(sc, sc.gains, {.record = true, .decimation = 1});
  ASSERT_FALSE(r.metrics.diverged);
  double during = 0.0, before = 0.0, after = 0.0;
  for (const LogRow& row : r.log) {
    const double e = row.error.head(3).cwiseAbs().maxCoeff();
    if (row.t > 4.0 && row.t < 5.0) before = std::max(before, e);
    if (row.t >= 5.0 && row.t < 6.05) during = std::max(during, e);
    if (row.t >= 6.05) after = std::max(after, e);
  }
  EXPECT_GT(during, 5.0 * before);  // the pulse is visible
  EXPECT_GT(during, 1e-3);
  EXPECT_LT(after, 1e-3);  // and rejected
}

TEST(Simulator, AbsurdGainsDivergeWithFinitePenalty) {
  const Scenario sc =
      test::scenario_from(test::base_yaml() + "initial_offset: 0.1\nlimits: {effort: 1.0e9}\n");
  for (const Gains& g : {Gains::uniform(6, -500.0, 0.0, -50.0, 0.5, 0.5),
                         Gains::uniform(6, 1e9, 1e9, 1e7, 0.106, 0.99)}) {
    const SimulationResult r = simulate(sc, g);
    SCOPED_TRACE(g.kp(0));
    EXPECT_TRUE(r.metrics.diverged);
    EXPECT_TRUE(std::isfinite(r.metrics.cost));
    EXPECT_GE(r.metrics.cost, sc.divergence.penalty);
    EXPECT_TRUE(std::isfinite(r.metrics.itae));
    EXPECT_LT(r.metrics.divergence_time, sc.horizon);
  }
}

TEST(Simulator, OperatorBankReuseGivesTheSameRun) {
  const Scenario sc = test::scenario_from(test::base_yaml(2.0) + "initial_offset: 0.1\n");
  const OperatorBank bank = OperatorBank::build(sc.gains, sc.operators);
  const SimulationResult a = simulate(sc, sc.gains);
  const SimulationResult b = simulate(sc, sc.gains, {.operators = &bank});
  EXPECT_EQ(a.metrics.itae, b.metrics.itae);
}

// A mismatched plant runs the modified chain's generated code (JIT-compiled, as a model that is
// not compiled in), which agrees with the templated algorithms on the same modified chain, and
// the templated algorithms when generated code is not allowed.
TEST(Simulator, PayloadMismatchRunsTheModifiedChainsGeneratedCode) {
  const std::string mismatch =
      "initial_offset: 0.05\nlimits: {effort: 1.0e6}\n"
      "mismatch: {payload_mass: 20, payload_com: [0, 0, 0.1], link_mass_scale: 1.2}\n";
  const Scenario sc = test::scenario_from(test::base_yaml(3.0) + mismatch);
  EXPECT_EQ(sc.plant->info().implementation, "generated");
  EXPECT_EQ(sc.plant->info().code_source, "jit");
  EXPECT_NE(sc.plant.get(), sc.model.get());
  PlantMismatch m;
  m.payload_mass = 20;
  m.payload_com = Eigen::Vector3d(0, 0, 0.1);
  m.link_mass_scale.assign(6, 1.2);
  const DynamicsPtr reference =
      make_templated_dynamics(apply_mismatch(rdyn::load_chain(sc.model_path), m));
  // Measured: 6.3e-16 relative at most over these states (M and b scaled by their largest entry).
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const JointVector q = JointVector::Random(6) * 2.0, qd = JointVector::Random(6) * 3.0;
    JointMatrix M(6, 6), Mr(6, 6);
    JointVector b(6), br(6);
    sc.plant->mass_and_bias(q, qd, M, b);
    reference->mass_and_bias(q, qd, Mr, br);
    worst = std::max({worst, (M - Mr).cwiseAbs().maxCoeff() / Mr.cwiseAbs().maxCoeff(),
                      (b - br).cwiseAbs().maxCoeff() / br.cwiseAbs().maxCoeff()});
  }
  std::printf("JIT plant vs templated on the modified chain: %.3g\n", worst);
  EXPECT_LE(worst, 3e-15);
  const SimulationResult r = simulate(sc, sc.gains);
  EXPECT_FALSE(r.metrics.diverged);
  const Scenario nominal =
      test::scenario_from(test::base_yaml(3.0) + "initial_offset: 0.05\nlimits: {effort: 1.0e6}\n");
  EXPECT_GT(r.metrics.itae, simulate(nominal, nominal.gains).metrics.itae);
  const Scenario templated = test::scenario_from(test::base_yaml(3.0) + mismatch, false);
  EXPECT_EQ(templated.plant->info().code_source, "templated");
  const double itae = simulate(templated, templated.gains).metrics.itae;
  std::printf("ITAE, JIT plant vs templated plant: %.3g relative\n",
              std::abs(itae / r.metrics.itae - 1.0));
  // Measured: equal (0 relative); the bound allows rounding-level differences of the two codes.
  EXPECT_NEAR(itae, r.metrics.itae, 1e-12 * r.metrics.itae);
}

TEST(Feasibility, PaperJoint2CannotHoldTheFinalPose) {
  const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  const FeasibilityReport f = check_feasibility(sc);
  EXPECT_FALSE(f.feasible);
  EXPECT_GT(f.peak_torque(1), 875.0);  // gravity alone at q_fin: ~876 N·m > 800 N·m
  EXPECT_LT(f.peak_torque(1), 890.0);
  EXPECT_LT(f.margin(1), -75.0);
  EXPECT_GT(f.peak_time(1), 9.0);
  JointVector tau;
  const JointVector zero = JointVector::Zero(6);
  sc.model->inverse_dynamics(sc.reference.end(), zero, zero, tau);
  EXPECT_NEAR(std::abs(tau(1)), 876.0, 1.0);
  EXPECT_GT(f.margin(0), 0.0);
  const std::string table = feasibility_table(sc, f);
  EXPECT_NE(table.find("INFEASIBLE"), std::string::npos);
}

TEST(Simulator, ConcurrentRunsShareTheScenario) {
  const Scenario sc = load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml");
  const OperatorBank bank = OperatorBank::build(sc.gains, sc.operators);
  const double expected = simulate(sc, sc.gains, {.operators = &bank}).metrics.itae;
  std::vector<double> itae(4, 0.0);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back(
        [&, i] { itae[i] = simulate(sc, sc.gains, {.operators = &bank}).metrics.itae; });
  }
  for (std::thread& t : threads) t.join();
  for (double v : itae) EXPECT_EQ(v, expected);
}

// Outputs that belong together (fopid simulate's trajectory and summary, a tuning's result and
// history, the paper's folder) are written as one set: when one file of the set cannot be
// written, none is changed and no temporary is left behind.
TEST(FileOutput, SetIsWrittenWhollyOrNotAtAll) {
  const fs::path dir = scratch("file_set");
  rdyn::write_files_atomically({{dir / "a.txt", "old a"}, {dir / "b.txt", "old b"}});
  EXPECT_EQ(rdyn::read_file(dir / "a.txt"), "old a");
  EXPECT_EQ(rdyn::read_file(dir / "b.txt"), "old b");
  // The second file's folder does not exist: its temporary cannot be created.
  try {
    rdyn::write_files_atomically({{dir / "a.txt", "new a"}, {dir / "missing" / "c.txt", "c"}});
    ADD_FAILURE() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("c.txt"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rdyn::read_file(dir / "a.txt"), "old a");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a.txt", "b.txt"}));
  rdyn::write_files_atomically({{dir / "a.txt", "new a"}, {dir / "b.txt", "new b"}});
  EXPECT_EQ(rdyn::read_file(dir / "a.txt"), "new a");
  EXPECT_EQ(rdyn::read_file(dir / "b.txt"), "new b");
}
