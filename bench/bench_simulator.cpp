// The paper scenario (scenarios/paper.yaml: 10 s, 1 ms control, RK4 at 1 ms, Table 2 gains,
// pulse and noise) end to end, with three dynamics back ends for plant and controller:
//   Simulate_Generated  the compiled-in urdf2dyn code (the default path),
//   Simulate_Templated  rdyn's templated double algorithms (CRBA + RNEA),
//   Simulate_Kdl        KDL ChainDynParam: JntToMass + JntToCoriolis + JntToGravity,
// all through the same fopid::simulate loop (KDL behind the RobotDynamics interface), and the
// cost of building the fractional operators (soe kernels) once per (λ, μ).
// Batched simulation (fopid/batch_simulator.hpp): BatchedOverScalar/W runs the same 8 candidates
// (different kp, λ, μ; operator banks prebuilt) through simulate() one by one and through
// simulate_batch with W lanes (2 = SSE2, 4 = AVX2, 8 = AVX-512), alternately in every
// iteration, on one core; counters: ms per candidate of each and `speedup`, the median over
// the iterations of the per-iteration ratio scalar / batched (candidate-simulations per
// second per core, batched over scalar, same run). BatchedOverScalar/8/4 and /8/6: 4 and 6 of
// the 8 candidates diverge early (kp < 0); counter `compactions`: how often the survivors moved
// to a narrower instruction set; `bank_ms_per_candidate`: building the candidate's operators
// (two soe kernels; microseconds for the Oustaloup filters). batched_over_scalar/oustaloup/W and
// /refined_oustaloup/W: the same with the Oustaloup methods' IIR cascades on the lanes.
// FusedDynamicsOnLanes/W: one evaluation of M and C q̇ + G of the compiled-in model on W lanes
// (1 = doubles), `per_candidate` (s): the part of a run's cost that is its ~40 000 evaluations.
//   build/bin/bench_simulator --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   build/bin/bench_simulator --benchmark_filter=BatchedOverScalar
#include <benchmark/benchmark.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <chrono>
#include <kdl/chaindynparam.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "fopid/batch_simulator.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

// KDL behind the simulator's interface (not thread-safe: KDL solvers keep scratch state).
class KdlDynamics final : public fopid::RobotDynamics {
 public:
  KdlDynamics(const std::string& urdf, const fopid::DynamicsInfo& info) : info_(info) {
    info_.implementation = "kdl";
    const rdyn::Chain c = rdyn::load_chain(urdf);
    KDL::Tree tree;
    if (!kdl_parser::treeFromUrdfModel(*urdf::parseURDFFile(urdf), tree) ||
        !tree.getChain(c.root_link, c.tip_link, chain_)) {
      throw std::runtime_error("KDL cannot load " + urdf);
    }
    dyn_ = std::make_unique<KDL::ChainDynParam>(chain_, KDL::Vector(0, 0, -9.81));
    const unsigned n = chain_.getNrOfJoints();
    q_.resize(n);
    qd_.resize(n);
    c_.resize(n);
    g_.resize(n);
    m_.resize(n);
  }

  const fopid::DynamicsInfo& info() const override { return info_; }

  void mass_and_bias(const fopid::JointVector& q, const fopid::JointVector& qd,
                     fopid::JointMatrix& M, fopid::JointVector& b) const override {
    q_.data = q;
    qd_.data = qd;
    dyn_->JntToMass(q_, m_);
    dyn_->JntToCoriolis(q_, qd_, c_);
    dyn_->JntToGravity(q_, g_);
    M = m_.data;
    b = c_.data + g_.data;
  }

  void inverse_dynamics(const fopid::JointVector& q, const fopid::JointVector& qd,
                        const fopid::JointVector& qdd, fopid::JointVector& tau) const override {
    fopid::JointMatrix M;
    fopid::JointVector b;
    mass_and_bias(q, qd, M, b);
    tau = M * qdd + b;
  }

 private:
  fopid::DynamicsInfo info_;
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainDynParam> dyn_;
  mutable KDL::JntArray q_, qd_, c_, g_;
  mutable KDL::JntSpaceInertiaMatrix m_;
};

const std::string kPaper = std::string(FOPID_SOURCE_DIR) + "/scenarios/paper.yaml";

fopid::Scenario load(bool generated) {
  fopid::LoadOptions o;
  o.dynamics.allow_generated = generated;
  return fopid::load_scenario(kPaper, o);
}

void run(benchmark::State& state, const fopid::Scenario& sc) {
  const fopid::OperatorBank bank = fopid::OperatorBank::build(sc.gains, sc.operators);
  double itae = 0.0;
  for (auto _ : state) {
    const fopid::SimulationResult r = fopid::simulate(sc, sc.gains, {.operators = &bank});
    benchmark::DoNotOptimize(r.metrics.itae);  // const overload: input-only constraint
    itae = r.metrics.itae;
  }
  const fopid::SimulationResult check = fopid::simulate(sc, sc.gains, {.operators = &bank});
  state.counters["itae"] = benchmark::Counter(itae);
  state.counters["diverged"] = benchmark::Counter(check.metrics.diverged ? 1.0 : 0.0);
  state.SetLabel(sc.model->info().implementation);
}

void Simulate_Generated(benchmark::State& state) {
  run(state, load(true));
}

void Simulate_Templated(benchmark::State& state) {
  run(state, load(false));
}

void Simulate_Kdl(benchmark::State& state) {
  fopid::Scenario sc = load(true);
  const auto kdl = std::make_shared<KdlDynamics>(sc.model_path.string(), sc.model->info());
  sc.model = kdl;
  sc.plant = kdl;
  run(state, sc);
}

void Simulate_Generated_IncludingOperatorBuild(benchmark::State& state) {
  const fopid::Scenario sc = load(true);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fopid::simulate(sc, sc.gains).metrics.itae);
  }
}

void OperatorBank_Build(benchmark::State& state) {
  const fopid::Scenario sc = load(true);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fopid::OperatorBank::build(sc.gains, sc.operators));
  }
}

// The instruction set of `lanes` doubles, if this processor runs it.
std::optional<fopid::SimdArch> supported_arch(int lanes) {
  for (fopid::SimdArch a : fopid::supported_simd_archs()) {
    if (fopid::simd_lanes(a) == lanes) return a;
  }
  return std::nullopt;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void batched_over_scalar(benchmark::State& state, fopid::Method method) {
  const int lanes = static_cast<int>(state.range(0));
  const std::optional<fopid::SimdArch> arch = supported_arch(lanes);
  if (!arch) {
    state.SkipWithError("instruction set not supported here");
    return;
  }
  fopid::Scenario sc = load(true);
  sc.operators.method = method;
  std::vector<fopid::Gains> gains;
  const int diverging = static_cast<int>(state.range(1));
  for (int i = 0; i < 8; ++i) {
    // The last `diverging` candidates have kp = −500: they leave the error bound early.
    const double kp = i >= 8 - diverging ? -500.0 : 131.1 + 5.0 * i;
    gains.push_back(
        fopid::Gains::uniform(sc.dof(), kp, 155, 200, 0.106 + 0.05 * i, 0.99 - 0.04 * i));
  }
  using clock = std::chrono::steady_clock;
  std::vector<double> scalar_ms, batched_ms, ratio, bank_ms;
  double diverged = 0.0;
  fopid::BatchStats stats;
  for (auto _ : state) {
    // The candidates' operators, built before either run and timed apart: a tuner builds them
    // once per new (λ, μ), for whichever path simulates it.
    const auto tb = clock::now();
    std::vector<fopid::OperatorBank> banks;
    for (const fopid::Gains& g : gains)
      banks.push_back(fopid::OperatorBank::build(g, sc.operators));
    std::vector<const fopid::OperatorBank*> bank_ptrs;
    for (const fopid::OperatorBank& b : banks) bank_ptrs.push_back(&b);
    const auto t0 = clock::now();
    for (std::size_t i = 0; i < gains.size(); ++i) {
      benchmark::DoNotOptimize(
          fopid::simulate(sc, gains[i], {.operators = &banks[i]}).metrics.itae);
    }
    const auto t1 = clock::now();
    const auto r =
        fopid::simulate_batch(sc, gains, {.lanes = lanes, .operators = bank_ptrs, .stats = &stats});
    const auto t2 = clock::now();
    benchmark::DoNotOptimize(r.front().metrics.itae);
    diverged = 0.0;
    for (const auto& x : r) diverged += x.metrics.diverged;
    const double s = std::chrono::duration<double, std::milli>(t1 - t0).count() / 8.0;
    const double b = std::chrono::duration<double, std::milli>(t2 - t1).count() / 8.0;
    scalar_ms.push_back(s);
    batched_ms.push_back(b);
    bank_ms.push_back(std::chrono::duration<double, std::milli>(t0 - tb).count() / 8.0);
    ratio.push_back(s / b);
  }
  state.counters["scalar_ms_per_candidate"] = median(scalar_ms);
  state.counters["batched_ms_per_candidate"] = median(batched_ms);
  state.counters["speedup"] = median(ratio);
  state.counters["bank_ms_per_candidate"] = median(bank_ms);
  state.counters["diverged"] = diverged;
  state.counters["compactions"] = stats.compactions;
  state.SetLabel(std::string(fopid::to_string(*arch)));
}

void BatchedOverScalar(benchmark::State& state) {
  batched_over_scalar(state, fopid::Method::kSoe);
}

// The plant's and the controller's one evaluation of M(q) and C(q, q̇) q̇ + G(q), the compiled-in
// model's mass_and_bias_batch on W lanes (1: mass_and_bias on doubles), over 64 different states
// in turn: what one of a run's ~40 000 evaluations (RK4's four stages per control step) costs
// per candidate. Counter `per_candidate`: CPU time per call / W.
void FusedDynamicsOnLanes(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  const fopid::Scenario sc = load(true);
  const fopid::RobotDynamics& d = *sc.model;
  const int n = sc.dof();
  const std::optional<fopid::SimdArch> arch = supported_arch(lanes);
  if (lanes != 1 && !arch) {
    state.SkipWithError("instruction set not supported here");
    return;
  }
  constexpr int kStates = 64;
  const std::size_t w = static_cast<std::size_t>(lanes), dof = static_cast<std::size_t>(n);
  std::vector<double> q(kStates * dof * w), qd(q.size()), M(kStates * dof * dof * w), b(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    q[i] = std::sin(0.37 * static_cast<double>(i));
    qd[i] = std::cos(0.11 * static_cast<double>(i));
  }
  fopid::JointVector qv(n), qdv(n), bv(n);
  fopid::JointMatrix Mv(n, n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < kStates; ++k) {
      if (lanes == 1) {
        qv = Eigen::Map<const Eigen::VectorXd>(&q[k * dof], n);
        qdv = Eigen::Map<const Eigen::VectorXd>(&qd[k * dof], n);
        d.mass_and_bias(qv, qdv, Mv, bv);
        benchmark::DoNotOptimize(bv.data());
      } else {
        d.mass_and_bias_batch(*arch, &q[k * dof * w], &qd[k * dof * w], &M[k * dof * dof * w],
                              &b[k * dof * w]);
      }
    }
    benchmark::ClobberMemory();
  }
  state.counters["per_candidate"] = benchmark::Counter(
      static_cast<double>(kStates * lanes),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(lanes == 1 ? "double" : std::string(fopid::to_string(*arch)));
}

}  // namespace

// Args: lanes, how many of the 8 candidates diverge (a diverged lane occupies its lane until at
// most half of the group's lanes run, then the survivors go on on a narrower instruction set;
// the scalar runs stop at the divergence).
BENCHMARK(BatchedOverScalar)
    ->Args({2, 0})
    ->Args({4, 0})
    ->Args({8, 0})
    ->Args({8, 4})
    ->Args({8, 6})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
// The same with the operators as Oustaloup IIR cascades (operator.method oustaloup or
// refined-oustaloup), whose lanes need no kernel construction.
BENCHMARK_CAPTURE(batched_over_scalar, oustaloup, fopid::Method::kOustaloup)
    ->Args({4, 0})
    ->Args({8, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(batched_over_scalar, refined_oustaloup, fopid::Method::kRefinedOustaloup)
    ->Args({4, 0})
    ->Args({8, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(FusedDynamicsOnLanes)->Arg(1)->Arg(2)->Arg(4)->Arg(8);
BENCHMARK(Simulate_Generated)->Unit(benchmark::kMillisecond);
BENCHMARK(Simulate_Templated)->Unit(benchmark::kMillisecond);
BENCHMARK(Simulate_Kdl)->Unit(benchmark::kMillisecond);
BENCHMARK(Simulate_Generated_IncludingOperatorBuild)->Unit(benchmark::kMillisecond);
BENCHMARK(OperatorBank_Build)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
