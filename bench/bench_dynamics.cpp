// Speed of the generated closed-form dynamics of the Fanuc M-710iC/70 against the project's
// templated double algorithms and KDL's ChainDynParam, measured in the same run over the same
// 256 random states. After the benchmarks, main() prints the key ratios (generated vs KDL,
// generated vs templated) computed from this run's medians (or means, or single runs).
//
//   build/bin/bench_dynamics --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chaindynparam.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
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
    dyn::inverse_dynamics(states().q[k].data(), states().qd[k].data(), states().qdd[k].data(), tau);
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
  std::pair<double, double> get(const std::string& name, std::string* basis) const {
    const auto it = times_.find(name);
    if (it == times_.end()) return {0.0, 0.0};
    const Times& t = it->second;
    if (t.median.first > 0.0) {
      *basis = "median";
      return t.median;
    }
    if (t.mean.first > 0.0) {
      *basis = "mean";
      return t.mean;
    }
    if (t.single.empty()) return {0.0, 0.0};
    std::vector<double> re, cp;
    for (const auto& [real, cpu] : t.single) {
      re.push_back(real);
      cp.push_back(cpu);
    }
    std::sort(re.begin(), re.end());
    std::sort(cp.begin(), cp.end());
    *basis = t.single.size() == 1 ? "single run" : "median of runs";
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
    double target;  // 0: no target
    const char* what;
  };
  const Ratio ratios[] = {
      {"Kdl_MassPlusCoriolisPlusGravity", "Generated_MassPlusBias", 20.0, "M + C.qd + G vs KDL"},
      {"Kdl_MassPlusCoriolisPlusGravity", "Generated_MassAndBiasFused", 20.0,
       "M + C.qd + G (fused) vs KDL"},
      {"Templated_MassPlusBias", "Generated_MassPlusBias", 3.0, "M + C.qd + G vs templated"},
      {"Templated_MassPlusBias", "Generated_MassAndBiasFused", 3.0,
       "M + C.qd + G (fused) vs templated"},
      {"Kdl_JntToMass", "Generated_MassMatrix", 0.0, "M vs KDL"},
      {"Templated_Crba", "Generated_MassMatrix", 0.0, "M vs templated"},
      {"Kdl_JntToGravity", "Generated_Gravity", 0.0, "G vs KDL"},
      {"Kdl_JntToCoriolis", "Generated_Bias", 0.0, "KDL C.qd vs generated C.qd + G"},
      {"Templated_Bias", "Generated_Bias", 0.0, "C.qd + G vs templated"},
      {"Templated_Rnea", "Generated_InverseDynamics", 0.0, "inverse dynamics vs templated"},
      {"Templated_CoriolisMatrix", "Generated_CoriolisMatrix", 0.0, "C matrix vs templated"},
      {"Generated_MassPlusBias", "Generated_MassAndBiasFused", 0.0, "fused vs separate calls"},
  };
  std::fprintf(out,
               "\nRatios from this run (time of the first / time of the second; > 1 means "
               "the second is faster):\n");
  std::fprintf(out, "%-34s %-34s %-34s %8s %8s  %s\n", "slower", "faster", "what", "real", "cpu",
               "target");
  for (const Ratio& r : ratios) {
    std::string b1, b2;
    const auto s = rep.get(r.slow, &b1);
    const auto f = rep.get(r.fast, &b2);
    if (s.first <= 0.0 || f.first <= 0.0) continue;
    const double real = s.first / f.first, cpu = s.second / f.second;
    std::string verdict;
    if (r.target > 0.0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, ">= %.0fx: %s", r.target,
                    real >= r.target ? "met" : "NOT met");
      verdict = buf;
    }
    std::fprintf(out, "%-34s %-34s %-34s %7.2fx %7.2fx  %s\n", r.slow, r.fast, r.what, real, cpu,
                 verdict.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  print_ratios(reporter);
  return 0;
}
