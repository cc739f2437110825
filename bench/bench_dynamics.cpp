// Speed of the generated closed-form dynamics of the Fanuc M-710iC/70 against the project's
// templated double algorithms and KDL's ChainDynParam, measured in the same run over the same
// 256 random states. Ratios printed by scripts/bench_ratios.py (or read the medians).
//
//   build/bin/bench_dynamics --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <kdl/chaindynparam.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <random>
#include <string>
#include <vector>

#include "fanuc_m710ic70/fanuc_m710ic70.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

namespace dyn = fanuc_m710ic70;
constexpr int kN = dyn::kDof;
constexpr int kStates = 256;
const std::string kUrdf = std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf";

struct States {
  std::vector<Eigen::Matrix<double, kN, 1>> q, qd, qdd;
  States() {
    std::mt19937_64 rng(2023);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < kStates; ++s) {
      Eigen::Matrix<double, kN, 1> a, b, c;
      for (int i = 0; i < kN; ++i) {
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
const States& states() {
  static const States s;
  return s;
}

// ---- generated code ----
void Generated_MassMatrix(benchmark::State& st) {
  double m[kN * kN];
  int k = 0;
  for (auto _ : st) {
    dyn::mass_matrix(states().q[k].data(), m);
    benchmark::DoNotOptimize(m);
    k = (k + 1) % kStates;
  }
}
void Generated_CoriolisMatrix(benchmark::State& st) {
  double c[kN * kN];
  int k = 0;
  for (auto _ : st) {
    dyn::coriolis_matrix(states().q[k].data(), states().qd[k].data(), c);
    benchmark::DoNotOptimize(c);
    k = (k + 1) % kStates;
  }
}
void Generated_Gravity(benchmark::State& st) {
  double g[kN];
  int k = 0;
  for (auto _ : st) {
    dyn::gravity(states().q[k].data(), g);
    benchmark::DoNotOptimize(g);
    k = (k + 1) % kStates;
  }
}
void Generated_Bias(benchmark::State& st) {
  double b[kN];
  int k = 0;
  for (auto _ : st) {
    dyn::bias(states().q[k].data(), states().qd[k].data(), b);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}
void Generated_InverseDynamics(benchmark::State& st) {
  double tau[kN];
  int k = 0;
  for (auto _ : st) {
    dyn::inverse_dynamics(states().q[k].data(), states().qd[k].data(), states().qdd[k].data(),
                          tau);
    benchmark::DoNotOptimize(tau);
    k = (k + 1) % kStates;
  }
}
// M + C·q̇ + G as separate calls (mass_matrix + bias), and fused.
void Generated_MassPlusBias(benchmark::State& st) {
  double m[kN * kN], b[kN];
  int k = 0;
  for (auto _ : st) {
    dyn::mass_matrix(states().q[k].data(), m);
    dyn::bias(states().q[k].data(), states().qd[k].data(), b);
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}
void Generated_MassAndBiasFused(benchmark::State& st) {
  double m[kN * kN], b[kN];
  int k = 0;
  for (auto _ : st) {
    dyn::mass_matrix_and_bias(states().q[k].data(), states().qd[k].data(), m, b);
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(b);
    k = (k + 1) % kStates;
  }
}

// ---- templated double algorithms ----
const rdyn::Model<double>& model() {
  static const rdyn::Model<double> m = rdyn::make_model(rdyn::load_chain(kUrdf));
  return m;
}
void Templated_Crba(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states().q[k];
    benchmark::DoNotOptimize(rdyn::crba(model(), q));
    k = (k + 1) % kStates;
  }
}
void Templated_Bias(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states().q[k], qd = states().qd[k];
    benchmark::DoNotOptimize(rdyn::bias_torque(model(), q, qd));
    k = (k + 1) % kStates;
  }
}
void Templated_Rnea(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states().q[k], qd = states().qd[k], qdd = states().qdd[k];
    benchmark::DoNotOptimize(rdyn::rnea(model(), q, qd, qdd));
    k = (k + 1) % kStates;
  }
}
void Templated_CoriolisMatrix(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states().q[k], qd = states().qd[k];
    benchmark::DoNotOptimize(rdyn::coriolis_matrix(model(), q, qd));
    k = (k + 1) % kStates;
  }
}
void Templated_MassPlusBias(benchmark::State& st) {
  int k = 0;
  for (auto _ : st) {
    const Eigen::VectorXd q = states().q[k], qd = states().qd[k];
    benchmark::DoNotOptimize(rdyn::crba(model(), q));
    benchmark::DoNotOptimize(rdyn::bias_torque(model(), q, qd));
    k = (k + 1) % kStates;
  }
}

// ---- KDL ----
struct Kdl {
  KDL::Chain chain;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  Kdl() {
    const rdyn::Chain c = rdyn::load_chain(kUrdf);
    KDL::Tree tree;
    kdl_parser::treeFromUrdfModel(*urdf::parseURDFFile(kUrdf), tree);
    tree.getChain(c.root_link, c.tip_link, chain);
    dyn = std::make_unique<KDL::ChainDynParam>(chain, KDL::Vector(0, 0, -9.81));
  }
};
Kdl& kdl() {
  static Kdl k;
  return k;
}
void Kdl_JntToMass(benchmark::State& st) {
  KDL::JntArray q(kN);
  KDL::JntSpaceInertiaMatrix m(kN);
  int k = 0;
  for (auto _ : st) {
    q.data = states().q[k];
    kdl().dyn->JntToMass(q, m);
    benchmark::DoNotOptimize(m.data);
    k = (k + 1) % kStates;
  }
}
void Kdl_JntToCoriolis(benchmark::State& st) {
  KDL::JntArray q(kN), qd(kN), c(kN);
  int k = 0;
  for (auto _ : st) {
    q.data = states().q[k];
    qd.data = states().qd[k];
    kdl().dyn->JntToCoriolis(q, qd, c);
    benchmark::DoNotOptimize(c.data);
    k = (k + 1) % kStates;
  }
}
void Kdl_JntToGravity(benchmark::State& st) {
  KDL::JntArray q(kN), g(kN);
  int k = 0;
  for (auto _ : st) {
    q.data = states().q[k];
    kdl().dyn->JntToGravity(q, g);
    benchmark::DoNotOptimize(g.data);
    k = (k + 1) % kStates;
  }
}
void Kdl_MassPlusCoriolisPlusGravity(benchmark::State& st) {
  KDL::JntArray q(kN), qd(kN), c(kN), g(kN);
  KDL::JntSpaceInertiaMatrix m(kN);
  int k = 0;
  for (auto _ : st) {
    q.data = states().q[k];
    qd.data = states().qd[k];
    kdl().dyn->JntToMass(q, m);
    kdl().dyn->JntToCoriolis(q, qd, c);
    kdl().dyn->JntToGravity(q, g);
    benchmark::DoNotOptimize(m.data);
    benchmark::DoNotOptimize(c.data);
    benchmark::DoNotOptimize(g.data);
    k = (k + 1) % kStates;
  }
}

BENCHMARK(Generated_MassMatrix);
BENCHMARK(Generated_CoriolisMatrix);
BENCHMARK(Generated_Gravity);
BENCHMARK(Generated_Bias);
BENCHMARK(Generated_InverseDynamics);
BENCHMARK(Generated_MassPlusBias);
BENCHMARK(Generated_MassAndBiasFused);
BENCHMARK(Templated_Crba);
BENCHMARK(Templated_Bias);
BENCHMARK(Templated_Rnea);
BENCHMARK(Templated_CoriolisMatrix);
BENCHMARK(Templated_MassPlusBias);
BENCHMARK(Kdl_JntToMass);
BENCHMARK(Kdl_JntToCoriolis);
BENCHMARK(Kdl_JntToGravity);
BENCHMARK(Kdl_MassPlusCoriolisPlusGravity);

}  // namespace

BENCHMARK_MAIN();
