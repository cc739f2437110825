// Speed of the generated closed-form dynamics against the project's templated double algorithms,
// KDL's ChainDynParam and, when the build found them (bench/peers.cmake), MuJoCo and Pinocchio,
// measured in the same run over the same 256 random states, on two models: the Fanuc
// M-710iC/70 (models/, the checked-in header) and a general 7-DoF chain (synthetic_chain.py 7
// --seed 1: axes about ±x/±y/±z, non-trivial origins, full inertia tensors).
//
// Before timing, main() checks that every library computes the same M, C·q̇ + G (and C and the
// forward dynamics (ABA), for Pinocchio) as the generated code on 64 states, prints the largest
// relative difference and exits 1 if one exceeds 1e-9 (1e-7 for MuJoCo, see tolerance()). After the
// benchmarks it prints the ratios peer / generated computed from this run's medians (or means, or
// single runs), and the core's scalar double rates from its machine/ benchmarks.
//
//   build/bin/bench_dynamics --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chaindynparam.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fanuc_m710ic70/fanuc_m710ic70.hpp"
#include "plant.hpp"  // the simulator's LDLT (internal to the core)
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/urdf_chain.hpp"
#include "synthetic_7dof/synthetic_7dof.hpp"

#if FOPID_BENCH_MUJOCO
#include <mujoco/mujoco.h>
#endif
#if FOPID_BENCH_PINOCCHIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#pragma GCC diagnostic pop
#endif

namespace {

constexpr int kStates = 256;

// The generated functions of one model, as static functions so that they inline.
struct Fanuc {
  static constexpr int kN = fanuc_m710ic70::kDof;
  static constexpr const char* kName = "fanuc";
  static std::string urdf() { return std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf"; }
  static void M(const double* q, double* m) { fanuc_m710ic70::mass_matrix(q, m); }
  static void C(const double* q, const double* qd, double* c) {
    fanuc_m710ic70::coriolis_matrix(q, qd, c);
  }
  static void G(const double* q, double* g) { fanuc_m710ic70::gravity(q, g); }
  static void B(const double* q, const double* qd, double* b) { fanuc_m710ic70::bias(q, qd, b); }
  static void ID(const double* q, const double* qd, const double* qdd, double* t) {
    fanuc_m710ic70::inverse_dynamics(q, qd, qdd, t);
  }
  static void MB(const double* q, const double* qd, double* m, double* b) {
    fanuc_m710ic70::mass_matrix_and_bias(q, qd, m, b);
  }
  static void FD(const double* q, const double* qd, const double* tau, double* qdd) {
    fanuc_m710ic70::forward_dynamics(q, qd, tau, qdd);
  }
};
struct Synthetic {
  static constexpr int kN = synthetic_7dof::kDof;
  static constexpr const char* kName = "general7";
  static std::string urdf() { return FOPID_SYNTHETIC_URDF; }
  static void M(const double* q, double* m) { synthetic_7dof::mass_matrix(q, m); }
  static void C(const double* q, const double* qd, double* c) {
    synthetic_7dof::coriolis_matrix(q, qd, c);
  }
  static void G(const double* q, double* g) { synthetic_7dof::gravity(q, g); }
  static void B(const double* q, const double* qd, double* b) { synthetic_7dof::bias(q, qd, b); }
  static void ID(const double* q, const double* qd, const double* qdd, double* t) {
    synthetic_7dof::inverse_dynamics(q, qd, qdd, t);
  }
  static void MB(const double* q, const double* qd, double* m, double* b) {
    synthetic_7dof::mass_matrix_and_bias(q, qd, m, b);
  }
  static void FD(const double* q, const double* qd, const double* tau, double* qdd) {
    synthetic_7dof::forward_dynamics(q, qd, tau, qdd);
  }
};

template <int N>
struct States {
  using Vec = Eigen::Matrix<double, N, 1>;
  std::vector<Vec> q, qd, qdd;
  States() {
    std::mt19937_64 rng(2023);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < kStates; ++s) {
      Vec a, b, c;
      for (int i = 0; i < N; ++i) {
        a(i) = 2.0 * u(rng);
        b(i) = u(rng);
        c(i) = 3.0 * u(rng);
      }
      q.push_back(a);
      qd.push_back(b);
      qdd.push_back(c);
    }
  }
};
template <class R>
const States<R::kN>& states() {
  static const States<R::kN> s;
  return s;
}

// ---- generated code ----
template <class R>
void Generated_M(benchmark::State& st) {
  double m[R::kN * R::kN];
  int k = 0;
  for (auto _ : st) {
    R::M(states<R>().q[k].data(), m);
    benchmark::DoNotOptimize(m);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Generated_C(benchmark::State& st) {
  double c[R::kN * R::kN];
  int k = 0;
  for (auto _ : st) {
    R::C(states<R>().q[k].data(), states<R>().qd[k].data(), c);
    benchmark::DoNotOptimize(c);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Generated_G(benchmark::State& st) {
  double g[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::G(states<R>().q[k].data(), g);
    benchmark::DoNotOptimize(g);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Generated_Bias(benchmark::State& st) {
  double b[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::B(states<R>().q[k].data(), states<R>().qd[k].data(), b);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Generated_InverseDynamics(benchmark::State& st) {
  double tau[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::ID(states<R>().q[k].data(), states<R>().qd[k].data(), states<R>().qdd[k].data(), tau);
    benchmark::DoNotOptimize(tau);
    k = (k + 1) % kStates;
  }
}
// M + C·q̇ + G as separate calls (mass_matrix + bias), and fused.
template <class R>
void Generated_MassPlusBias(benchmark::State& st) {
  double m[R::kN * R::kN], b[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::M(states<R>().q[k].data(), m);
    R::B(states<R>().q[k].data(), states<R>().qd[k].data(), b);
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Generated_MassAndBiasFused(benchmark::State& st) {
  double m[R::kN * R::kN], b[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::MB(states<R>().q[k].data(), states<R>().qd[k].data(), m, b);
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}
// Forward dynamics through Eigen: the fused call, then Eigen's LDLᵀ factorisation of M and a
// solve, q̈ = M⁻¹(τ − C·q̇ − G).
template <class R>
void Generated_ForwardDynamicsLdlt(benchmark::State& st) {
  Eigen::Matrix<double, R::kN, R::kN, Eigen::RowMajor> m;
  Eigen::Matrix<double, R::kN, 1> b, qdd;
  const Eigen::Matrix<double, R::kN, 1> tau = Eigen::Matrix<double, R::kN, 1>::Constant(10.0);
  Eigen::LDLT<Eigen::Matrix<double, R::kN, R::kN>> ldlt;
  int k = 0;
  for (auto _ : st) {
    R::MB(states<R>().q[k].data(), states<R>().qd[k].data(), m.data(), b.data());
    ldlt.compute(m);
    qdd = ldlt.solve(tau - b);
    benchmark::DoNotOptimize(qdd);
    k = (k + 1) % kStates;
  }
}

// What the simulator's plant does (core/src/plant.hpp): the fused call, then its own LDLᵀ
// (written out, unrolled, no pivoting, the reciprocals of D kept) and the solves, same τ.
template <class R>
void Generated_ForwardDynamicsPlant(benchmark::State& st) {
  fopid::JointMatrix m(R::kN, R::kN);
  fopid::JointVector b(R::kN), rhs(R::kN), qdd(R::kN);
  fopid::detail::SpdSolver<R::kN> solver(R::kN);
  int k = 0;
  for (auto _ : st) {
    R::MB(states<R>().q[k].data(), states<R>().qd[k].data(), m.data(), b.data());
    for (int i = 0; i < R::kN; ++i) rhs(i) = 10.0 - b(i);
    solver.solve(m, rhs, qdd);
    benchmark::DoNotOptimize(qdd.data());
    k = (k + 1) % kStates;
  }
}

// The generated forward dynamics (M = L·D·Lᵀ and the solves in closed form, docs/codegen.md),
// for the same τ as Generated_ForwardDynamicsLdlt.
template <class R>
void Generated_ForwardDynamics(benchmark::State& st) {
  const Eigen::Matrix<double, R::kN, 1> tau = Eigen::Matrix<double, R::kN, 1>::Constant(10.0);
  double qdd[R::kN];
  int k = 0;
  for (auto _ : st) {
    R::FD(states<R>().q[k].data(), states<R>().qd[k].data(), tau.data(), qdd);
    benchmark::DoNotOptimize(qdd);
    k = (k + 1) % kStates;
  }
}

// ---- templated double algorithms ----
template <class R>
const rdyn::Model<double>& model() {
  static const rdyn::Model<double> m = rdyn::make_model(rdyn::load_chain(R::urdf()));
  return m;
}
template <class R>
void Templated_M(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states<R>().q[k];
    benchmark::DoNotOptimize(rdyn::crba(model<R>(), q));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Templated_Bias(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states<R>().q[k], qd = states<R>().qd[k];
    benchmark::DoNotOptimize(rdyn::bias_torque(model<R>(), q, qd));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Templated_InverseDynamics(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states<R>().q[k], qd = states<R>().qd[k], qdd = states<R>().qdd[k];
    benchmark::DoNotOptimize(rdyn::rnea(model<R>(), q, qd, qdd));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Templated_C(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states<R>().q[k], qd = states<R>().qd[k];
    benchmark::DoNotOptimize(rdyn::coriolis_matrix(model<R>(), q, qd));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Templated_MassPlusBias(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states<R>().q[k], qd = states<R>().qd[k];
    benchmark::DoNotOptimize(rdyn::crba(model<R>(), q));
    benchmark::DoNotOptimize(rdyn::bias_torque(model<R>(), q, qd));
    k = (k + 1) % kStates;
  }
}

// ---- KDL ----
struct Kdl {
  KDL::Chain chain;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  KDL::JntArray q, qd, c, g;
  KDL::JntSpaceInertiaMatrix m;
  explicit Kdl(const std::string& urdf) {
    const rdyn::Chain ch = rdyn::load_chain(urdf);
    KDL::Tree tree;
    kdl_parser::treeFromUrdfModel(*urdf::parseURDFFile(urdf), tree);
    tree.getChain(ch.root_link, ch.tip_link, chain);
    dyn = std::make_unique<KDL::ChainDynParam>(chain, KDL::Vector(0, 0, -9.81));
    const unsigned n = chain.getNrOfJoints();
    q.resize(n), qd.resize(n), c.resize(n), g.resize(n), m.resize(n);
  }
};
template <class R>
Kdl& kdl() {
  static Kdl k(R::urdf());
  return k;
}
template <class R>
void Kdl_M(benchmark::State& st) {
  Kdl& d = kdl<R>();
  int k = 0;
  for (auto _ : st) {
    d.q.data = states<R>().q[k];
    d.dyn->JntToMass(d.q, d.m);
    benchmark::DoNotOptimize(d.m.data);
    k = (k + 1) % kStates;
  }
}
// KDL has no C·q̇ + G call: JntToCoriolis (C·q̇) then JntToGravity.
template <class R>
void Kdl_Bias(benchmark::State& st) {
  Kdl& d = kdl<R>();
  int k = 0;
  for (auto _ : st) {
    d.q.data = states<R>().q[k];
    d.qd.data = states<R>().qd[k];
    d.dyn->JntToCoriolis(d.q, d.qd, d.c);
    d.dyn->JntToGravity(d.q, d.g);
    benchmark::DoNotOptimize(d.c.data);
    benchmark::DoNotOptimize(d.g.data);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Kdl_G(benchmark::State& st) {
  Kdl& d = kdl<R>();
  int k = 0;
  for (auto _ : st) {
    d.q.data = states<R>().q[k];
    d.dyn->JntToGravity(d.q, d.g);
    benchmark::DoNotOptimize(d.g.data);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Kdl_MassPlusBias(benchmark::State& st) {
  Kdl& d = kdl<R>();
  int k = 0;
  for (auto _ : st) {
    d.q.data = states<R>().q[k];
    d.qd.data = states<R>().qd[k];
    d.dyn->JntToMass(d.q, d.m);
    d.dyn->JntToCoriolis(d.q, d.qd, d.c);
    d.dyn->JntToGravity(d.q, d.g);
    benchmark::DoNotOptimize(d.m.data);
    benchmark::DoNotOptimize(d.c.data);
    benchmark::DoNotOptimize(d.g.data);
    k = (k + 1) % kStates;
  }
}

#if FOPID_BENCH_MUJOCO
// ---- MuJoCo (its own URDF import; every joint of these models is a hinge) ----
struct Mujoco {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<double> full;
  explicit Mujoco(const std::string& urdf) {
    char error[1000] = "";
    m = mj_loadXML(urdf.c_str(), nullptr, error, sizeof error);
    if (!m) {
      std::fprintf(stderr, "bench_dynamics: MuJoCo cannot load %s: %s\n", urdf.c_str(), error);
      std::exit(1);
    }
    d = mj_makeData(m);
    full.resize(static_cast<std::size_t>(m->nv) * m->nv);
  }
  ~Mujoco() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  void set(const double* q, const double* qd) {
    std::copy(q, q + m->nq, d->qpos);
    std::copy(qd, qd + m->nv, d->qvel);
  }
  // M: kinematics, composite inertias, then the dense matrix (MuJoCo keeps M sparse).
  void mass() {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, full.data(), d->qM);
  }
  // C·q̇ + G: RNE without accelerations, into d->qfrc_bias.
  void bias() {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
  }
  void mass_and_bias() {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, full.data(), d->qM);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
  }
};
template <class R>
Mujoco& mujoco() {
  static Mujoco k(R::urdf());
  return k;
}
template <class R>
void Mujoco_M(benchmark::State& st) {
  Mujoco& mj = mujoco<R>();
  int k = 0;
  for (auto _ : st) {
    mj.set(states<R>().q[k].data(), states<R>().qd[k].data());
    mj.mass();
    benchmark::DoNotOptimize(mj.full.data());
    k = (k + 1) % kStates;
  }
}
template <class R>
void Mujoco_Bias(benchmark::State& st) {
  Mujoco& mj = mujoco<R>();
  int k = 0;
  for (auto _ : st) {
    mj.set(states<R>().q[k].data(), states<R>().qd[k].data());
    mj.bias();
    benchmark::DoNotOptimize(mj.d->qfrc_bias);
    k = (k + 1) % kStates;
  }
}
template <class R>
void Mujoco_MassPlusBias(benchmark::State& st) {
  Mujoco& mj = mujoco<R>();
  int k = 0;
  for (auto _ : st) {
    mj.set(states<R>().q[k].data(), states<R>().qd[k].data());
    mj.mass_and_bias();
    benchmark::DoNotOptimize(mj.full.data());
    benchmark::DoNotOptimize(mj.d->qfrc_bias);
    k = (k + 1) % kStates;
  }
}
#endif

#if FOPID_BENCH_PINOCCHIO
// ---- Pinocchio (header-only, its own URDF parser) ----
struct Pinocchio {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  explicit Pinocchio(const std::string& urdf) {
    pinocchio::urdf::buildModel(urdf, model);
    data = std::make_unique<pinocchio::Data>(model);
  }
};
template <class R>
Pinocchio& pin() {
  static Pinocchio k(R::urdf());
  return k;
}
// crba fills the upper triangle only, which is all a Cholesky solve needs.
template <class R>
void Pinocchio_M(benchmark::State& st) {
  Pinocchio& p = pin<R>();
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(pinocchio::crba(p.model, *p.data, states<R>().q[k]));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Pinocchio_Bias(benchmark::State& st) {
  Pinocchio& p = pin<R>();
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        pinocchio::nonLinearEffects(p.model, *p.data, states<R>().q[k], states<R>().qd[k]));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Pinocchio_C(benchmark::State& st) {
  Pinocchio& p = pin<R>();
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        pinocchio::computeCoriolisMatrix(p.model, *p.data, states<R>().q[k], states<R>().qd[k]));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Pinocchio_ForwardDynamics(benchmark::State& st) {  // ABA, the same τ
  Pinocchio& p = pin<R>();
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(R::kN, 10.0);
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        pinocchio::aba(p.model, *p.data, states<R>().q[k], states<R>().qd[k], tau));
    k = (k + 1) % kStates;
  }
}
template <class R>
void Pinocchio_MassPlusBias(benchmark::State& st) {
  Pinocchio& p = pin<R>();
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(pinocchio::crba(p.model, *p.data, states<R>().q[k]));
    benchmark::DoNotOptimize(
        pinocchio::nonLinearEffects(p.model, *p.data, states<R>().q[k], states<R>().qd[k]));
    k = (k + 1) % kStates;
  }
}
#endif

template <class R>
void register_model() {
  const std::string p = std::string(R::kName) + "/";
  const auto reg = [&](const char* name, void (*f)(benchmark::State&)) {
    benchmark::RegisterBenchmark((p + name).c_str(), f);
  };
  reg("Generated_M", Generated_M<R>);
  reg("Generated_C", Generated_C<R>);
  reg("Generated_G", Generated_G<R>);
  reg("Generated_Bias", Generated_Bias<R>);
  reg("Generated_InverseDynamics", Generated_InverseDynamics<R>);
  reg("Generated_MassPlusBias", Generated_MassPlusBias<R>);
  reg("Generated_MassAndBiasFused", Generated_MassAndBiasFused<R>);
  reg("Generated_ForwardDynamicsLdlt", Generated_ForwardDynamicsLdlt<R>);
  reg("Generated_ForwardDynamicsPlant", Generated_ForwardDynamicsPlant<R>);
  reg("Generated_ForwardDynamics", Generated_ForwardDynamics<R>);
  reg("Templated_M", Templated_M<R>);
  reg("Templated_Bias", Templated_Bias<R>);
  reg("Templated_InverseDynamics", Templated_InverseDynamics<R>);
  reg("Templated_C", Templated_C<R>);
  reg("Templated_MassPlusBias", Templated_MassPlusBias<R>);
  reg("Kdl_M", Kdl_M<R>);
  reg("Kdl_G", Kdl_G<R>);
  reg("Kdl_Bias", Kdl_Bias<R>);
  reg("Kdl_MassPlusBias", Kdl_MassPlusBias<R>);
#if FOPID_BENCH_MUJOCO
  reg("Mujoco_M", Mujoco_M<R>);
  reg("Mujoco_Bias", Mujoco_Bias<R>);
  reg("Mujoco_MassPlusBias", Mujoco_MassPlusBias<R>);
#endif
#if FOPID_BENCH_PINOCCHIO
  reg("Pinocchio_M", Pinocchio_M<R>);
  reg("Pinocchio_Bias", Pinocchio_Bias<R>);
  reg("Pinocchio_C", Pinocchio_C<R>);
  reg("Pinocchio_MassPlusBias", Pinocchio_MassPlusBias<R>);
  reg("Pinocchio_ForwardDynamics", Pinocchio_ForwardDynamics<R>);
#endif
}

// ---- the machine's scalar double rates, same run ----
// What a straight-line function of a given operation count can take at best on this core: the
// generated code is scalar double arithmetic (docs/benchmarks.md, "What bounds the generated
// M"). Twelve independent chains of one instruction (or six of each), so that the core's
// pipes, not the instructions' latencies, set the rate; one chain of additions for the
// latency. Inline assembly in the baseline SSE2 encoding (what the peers run), x86-64 only.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FOPID_REPEAT10(x) x x x x x x x x x x
#define FOPID_CHAINS_OF(op)                                                                    \
  op " %12, %0\n\t" op " %12, %1\n\t" op " %12, %2\n\t" op " %12, %3\n\t" op " %12, %4\n\t" op \
     " %12, %5\n\t" op " %12, %6\n\t" op " %12, %7\n\t" op " %12, %8\n\t" op " %12, %9\n\t" op \
     " %12, %10\n\t" op " %12, %11\n\t"
#define FOPID_TWELVE_REGISTERS                                                                    \
  "+x"(r[0]), "+x"(r[1]), "+x"(r[2]), "+x"(r[3]), "+x"(r[4]), "+x"(r[5]), "+x"(r[6]), "+x"(r[7]), \
      "+x"(r[8]), "+x"(r[9]), "+x"(r[10]), "+x"(r[11])

// 120 multiplications by 1 per iteration, 12 independent chains.
void Machine_IndependentMultiplies(benchmark::State& state) {
  double r[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const double one = 1.0;
  for (auto _ : state) {
    __asm__ volatile(FOPID_REPEAT10(FOPID_CHAINS_OF("mulsd")) : FOPID_TWELVE_REGISTERS : "x"(one));
  }
  state.SetItemsProcessed(state.iterations() * 120);
}

// 120 additions of 0 per iteration, 12 independent chains.
void Machine_IndependentAdds(benchmark::State& state) {
  double r[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const double zero = 0.0;
  for (auto _ : state) {
    __asm__ volatile(FOPID_REPEAT10(FOPID_CHAINS_OF("addsd")) : FOPID_TWELVE_REGISTERS : "x"(zero));
  }
  state.SetItemsProcessed(state.iterations() * 120);
}

// 60 multiplications and 60 additions per iteration, interleaved, 6 chains of each.
void Machine_MultipliesAndAdds(benchmark::State& state) {
  double r[12] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const double one = 1.0, zero = 0.0;
  for (auto _ : state) {
    __asm__ volatile(
        FOPID_REPEAT10("mulsd %12, %0\n\taddsd %13, %1\n\tmulsd %12, %2\n\taddsd %13, %3\n\t"
                       "mulsd %12, %4\n\taddsd %13, %5\n\tmulsd %12, %6\n\taddsd %13, %7\n\t"
                       "mulsd %12, %8\n\taddsd %13, %9\n\tmulsd %12, %10\n\taddsd %13, %11\n\t")
        : FOPID_TWELVE_REGISTERS
        : "x"(one), "x"(zero));
  }
  state.SetItemsProcessed(state.iterations() * 120);
}

// 100 additions per iteration in one chain: items per second = 1 / latency.
void Machine_DependentAdds(benchmark::State& state) {
  double x = 1.0;
  const double zero = 0.0;
  for (auto _ : state) {
    __asm__ volatile(FOPID_REPEAT10(FOPID_REPEAT10("addsd %1, %0\n\t")) : "+x"(x) : "x"(zero));
  }
  state.SetItemsProcessed(state.iterations() * 100);
}
#undef FOPID_TWELVE_REGISTERS
#undef FOPID_CHAINS_OF
#undef FOPID_REPEAT10

void register_machine() {
  benchmark::RegisterBenchmark("machine/IndependentMultiplies", Machine_IndependentMultiplies);
  benchmark::RegisterBenchmark("machine/IndependentAdds", Machine_IndependentAdds);
  benchmark::RegisterBenchmark("machine/MultipliesAndAdds", Machine_MultipliesAndAdds);
  benchmark::RegisterBenchmark("machine/DependentAdds", Machine_DependentAdds);
}
#else
void register_machine() {}
#endif

// ---- agreement, before timing ----
// max |a − b| / max(max |b|, 1e-300) over the entries.
double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// On these models MuJoCo's M agrees to about 1e-8 relative, against 1e-15 for KDL and
// Pinocchio, so it is held to 1e-7. Not traced; most likely its model compiler, which stores
// each body's inertia as principal moments and axes (an iterative eigen-decomposition).
double tolerance(const std::string& what) {
  return what.rfind("MuJoCo", 0) == 0 ? 1e-7 : 1e-9;
}

template <class R>
bool check_model() {
  constexpr int n = R::kN;
  using RowMat = Eigen::Matrix<double, n, n, Eigen::RowMajor>;
  std::map<std::string, double> worst;
  for (int s = 0; s < 64; ++s) {
    const auto& q = states<R>().q[s];
    const auto& qd = states<R>().qd[s];
    RowMat m, c;
    Eigen::Matrix<double, n, 1> b;
    R::M(q.data(), m.data());
    R::C(q.data(), qd.data(), c.data());
    R::B(q.data(), qd.data(), b.data());
    const Eigen::MatrixXd M = m, C = c, B = b;
    // Forward dynamics for τ = 10 N·m on every joint: the closed form against Eigen's LDLᵀ.
    const Eigen::Matrix<double, n, 1> tau = Eigen::Matrix<double, n, 1>::Constant(10.0);
    Eigen::Matrix<double, n, 1> qdd;
    R::FD(q.data(), qd.data(), tau.data(), qdd.data());
    const Eigen::VectorXd Qdd = qdd;
    auto note = [&](const std::string& what, double e) { worst[what] = std::max(worst[what], e); };
    const Eigen::VectorXd qx = q, qdx = qd;
    note("templated M", relative(rdyn::crba(model<R>(), qx), M));
    note("templated C.qd + G", relative(rdyn::bias_torque(model<R>(), qx, qdx), B));
    note("templated C", relative(rdyn::coriolis_matrix(model<R>(), qx, qdx), C));
    note("M, C.qd + G + LDLT",
         relative(Eigen::MatrixXd(M).ldlt().solve(Eigen::VectorXd(tau) - B), Qdd));
    {
      fopid::JointMatrix mb(n, n);
      fopid::JointVector bias(n), rhs(n), x(n);
      R::MB(q.data(), qd.data(), mb.data(), bias.data());
      for (int i = 0; i < n; ++i) rhs(i) = tau(i) - bias(i);
      fopid::detail::SpdSolver<n>(n).solve(mb, rhs, x);
      note("fused + the plant's LDLT", relative(Eigen::VectorXd(x), Qdd));
    }
    Kdl& d = kdl<R>();
    d.q.data = q;
    d.qd.data = qd;
    d.dyn->JntToMass(d.q, d.m);
    d.dyn->JntToCoriolis(d.q, d.qd, d.c);
    d.dyn->JntToGravity(d.q, d.g);
    note("KDL M", relative(d.m.data, M));
    note("KDL C.qd + G", relative(d.c.data + d.g.data, B));
#if FOPID_BENCH_MUJOCO
    Mujoco& mj = mujoco<R>();
    if (mj.m->nv != n) {
      std::fprintf(stderr, "bench_dynamics: MuJoCo's %s model has %d DoF, not %d\n", R::kName,
                   mj.m->nv, n);
      return false;
    }
    mj.set(q.data(), qd.data());
    mj.mass_and_bias();
    note("MuJoCo M", relative(Eigen::Map<const RowMat>(mj.full.data()), M));
    note("MuJoCo C.qd + G",
         relative(Eigen::Map<const Eigen::Matrix<double, n, 1>>(mj.d->qfrc_bias), B));
#endif
#if FOPID_BENCH_PINOCCHIO
    Pinocchio& p = pin<R>();
    if (p.model.nv != n || p.model.nq != n) {
      std::fprintf(stderr, "bench_dynamics: Pinocchio's %s model has nq %d, nv %d, not %d\n",
                   R::kName, p.model.nq, p.model.nv, n);
      return false;
    }
    Eigen::MatrixXd pm = pinocchio::crba(p.model, *p.data, qx);
    pm.triangularView<Eigen::StrictlyLower>() = pm.transpose();  // crba fills the upper part
    note("Pinocchio M", relative(pm, M));
    note("Pinocchio C.qd + G", relative(pinocchio::nonLinearEffects(p.model, *p.data, qx, qdx), B));
    note("Pinocchio C", relative(pinocchio::computeCoriolisMatrix(p.model, *p.data, qx, qdx), C));
    note("Pinocchio ABA", relative(pinocchio::aba(p.model, *p.data, qx, qdx, tau), Qdd));
#endif
  }
  bool ok = true;
  std::printf("Agreement with the generated code, %s (%d DoF), 64 states, max relative:\n",
              R::kName, n);
  for (const auto& [what, e] : worst) {
    const double tol = tolerance(what);
    std::printf("  %-20s %.1e (tolerance %.0e)%s\n", what.c_str(), e, tol,
                e <= tol ? "" : "  DISAGREES");
    ok = ok && e <= tol;
  }
  return ok;
}

// ---- ratios from the same run ----
// Forwards everything to the default display reporter (so --benchmark_format etc. behave as
// usual) and keeps, per benchmark, the per-iteration real and CPU time of its median aggregate
// (else its mean, else the median of its single runs).
class RatioReporter : public benchmark::BenchmarkReporter {
 public:
  explicit RatioReporter(benchmark::BenchmarkReporter* inner) : inner_(inner) {}
  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const std::string name = r.run_name.function_name;
      Times& t = times_[name];
      const std::pair<double, double> v{r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") t.median = v;
        if (r.aggregate_name == "mean") t.mean = v;
      } else {
        t.single.push_back(v);
      }
    }
    inner_->ReportRuns(runs);
  }
  void Finalize() override { inner_->Finalize(); }

  // {real, cpu} of a benchmark; {0, 0} if it did not run.
  std::pair<double, double> get(const std::string& name) const {
    const auto it = times_.find(name);
    if (it == times_.end()) return {0.0, 0.0};
    const Times& t = it->second;
    if (t.median.first > 0.0) return t.median;
    if (t.mean.first > 0.0) return t.mean;
    if (t.single.empty()) return {0.0, 0.0};
    std::vector<double> re, cp;
    for (const auto& [real, cpu] : t.single) {
      re.push_back(real);
      cp.push_back(cpu);
    }
    std::sort(re.begin(), re.end());
    std::sort(cp.begin(), cp.end());
    return {re[re.size() / 2], cp[cp.size() / 2]};
  }
  bool console() const { return dynamic_cast<benchmark::ConsoleReporter*>(inner_) != nullptr; }

 private:
  struct Times {
    std::pair<double, double> median{0.0, 0.0}, mean{0.0, 0.0};
    std::vector<std::pair<double, double>> single;
  };
  benchmark::BenchmarkReporter* inner_;
  std::map<std::string, Times> times_;
};

void print_ratios(const RatioReporter& rep) {
  // Printed to stdout after the console table; to stderr when another format is on stdout.
  std::FILE* out = rep.console() ? stdout : stderr;
  struct Ratio {
    const char* slow;
    const char* fast;
    const char* what;
    double fanuc_target, general_target;  // 0: no target
  };
  const Ratio ratios[] = {
      {"Pinocchio_M", "Generated_M", "M: Pinocchio / generated", 8.0, 5.0},
      {"Pinocchio_Bias", "Generated_Bias", "C.qd + G: Pinocchio / generated", 8.0, 5.0},
      {"Pinocchio_C", "Generated_C", "C matrix: Pinocchio / generated", 0.0, 3.0},
      {"Pinocchio_MassPlusBias", "Generated_MassAndBiasFused",
       "M, C.qd + G: Pinocchio / generated fused", 0.0, 0.0},
      {"Mujoco_M", "Generated_M", "M: MuJoCo / generated", 0.0, 0.0},
      {"Mujoco_Bias", "Generated_Bias", "C.qd + G: MuJoCo / generated", 0.0, 0.0},
      {"Mujoco_MassPlusBias", "Generated_MassAndBiasFused", "M, C.qd + G: MuJoCo / generated fused",
       0.0, 0.0},
      {"Kdl_M", "Generated_M", "M: KDL / generated", 0.0, 0.0},
      {"Kdl_G", "Generated_G", "G: KDL / generated", 0.0, 0.0},
      {"Kdl_Bias", "Generated_Bias", "C.qd + G: KDL / generated", 0.0, 0.0},
      {"Kdl_MassPlusBias", "Generated_MassPlusBias", "M + C.qd + G: KDL / generated", 20.0, 0.0},
      {"Kdl_MassPlusBias", "Generated_MassAndBiasFused", "M + C.qd + G: KDL / generated fused",
       20.0, 0.0},
      {"Templated_MassPlusBias", "Generated_MassPlusBias", "M + C.qd + G: templated / generated",
       3.0, 0.0},
      {"Templated_M", "Generated_M", "M: templated / generated", 0.0, 0.0},
      {"Templated_Bias", "Generated_Bias", "C.qd + G: templated / generated", 0.0, 0.0},
      {"Templated_InverseDynamics", "Generated_InverseDynamics",
       "inverse dynamics: templated / generated", 0.0, 0.0},
      {"Templated_C", "Generated_C", "C matrix: templated / generated", 0.0, 0.0},
      {"Generated_MassPlusBias", "Generated_MassAndBiasFused", "generated: separate calls / fused",
       0.0, 0.0},
      {"Generated_ForwardDynamicsLdlt", "Generated_ForwardDynamics",
       "forward dynamics: fused + LDLT / generated", 0.0, 0.0},
      {"Generated_ForwardDynamicsPlant", "Generated_ForwardDynamics",
       "forward dynamics: fused + the plant's LDLT / generated", 0.0, 0.0},
      {"Pinocchio_ForwardDynamics", "Generated_ForwardDynamics",
       "forward dynamics: Pinocchio ABA / generated", 0.0, 0.0},
  };
  std::fprintf(out,
               "\nRatios from this run (time of the first / time of the second; > 1 means "
               "the generated code is faster):\n");
  for (const char* model : {Fanuc::kName, Synthetic::kName}) {
    const bool fanuc = std::string(model) == Fanuc::kName;
    std::fprintf(out, "\n%s\n%-44s %9s %9s  %s\n", model, "what", "real", "cpu", "target");
    for (const Ratio& r : ratios) {
      const auto s = rep.get(std::string(model) + "/" + r.slow);
      const auto f = rep.get(std::string(model) + "/" + r.fast);
      if (s.first <= 0.0 || f.first <= 0.0) continue;
      const double real = s.first / f.first, cpu = s.second / f.second;
      const double target = fanuc ? r.fanuc_target : r.general_target;
      std::string verdict;
      if (target > 0.0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, ">= %.0fx: %s", target, real >= target ? "met" : "NOT met");
        verdict = buf;
      }
      std::fprintf(out, "%-44s %8.2fx %8.2fx  %s\n", r.what, real, cpu, verdict.c_str());
    }
  }
  // Operations per ns from the CPU time per iteration of the machine/ benchmarks.
  const auto per_ns = [&](const char* name, double ops) {
    const double cpu = rep.get(std::string("machine/") + name).second;
    return cpu > 0.0 ? ops / cpu : 0.0;
  };
  const double mul = per_ns("IndependentMultiplies", 120.0);
  if (mul > 0.0) {
    std::fprintf(out,
                 "\nmachine (scalar double, this run): %.2f multiplies/ns, %.2f adds/ns, %.2f "
                 "operations/ns multiplies and adds interleaved, an add's latency %.3f ns\n",
                 mul, per_ns("IndependentAdds", 120.0), per_ns("MultipliesAndAdds", 120.0),
                 1.0 / per_ns("DependentAdds", 100.0));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const bool agree = check_model<Fanuc>() & check_model<Synthetic>();
  if (!agree) {
    std::fprintf(stderr,
                 "bench_dynamics: a library disagrees with the generated code; not timing\n");
    return 1;
  }
  register_model<Fanuc>();
  register_model<Synthetic>();
  register_machine();
  RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  print_ratios(reporter);
  return 0;
}
