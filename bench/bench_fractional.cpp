// ns per step of the fractional operators at h = 1 ms over a 10 s horizon (10^4 steps per
// iteration, so the full-memory methods are measured at their average history length of 5000).
// Run: bench_fractional --benchmark_min_time=0.5s (results in docs/fractional.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "fopid/fractional.hpp"

namespace {

using fopid::Method;
using fopid::OperatorKind;

constexpr double kStep = 1e-3;
constexpr double kHorizon = 10.0;
constexpr int kSteps = 10000;

const std::vector<double>& input_signal() {
  static const std::vector<double> x = [] {
    std::vector<double> v(kSteps);
    for (int n = 0; n < kSteps; ++n)
      v[n] = std::sin(2.0 * n * kStep) + 0.3 * std::cos(7.0 * n * kStep);
    return v;
  }();
  return x;
}

void run(benchmark::State& state, const fopid::FractionalOperator& prototype) {
  fopid::FractionalOperator op = prototype;
  const std::vector<double>& x = input_signal();
  for (auto _ : state) {
    op.reset();
    double acc = 0.0;
    for (double v : x) acc += op.step(v);
    benchmark::DoNotOptimize(acc);
  }
  // Seconds of CPU time per step (printed with an SI prefix, e.g. "19.5n" = 19.5 ns).
  state.counters["per_step"] = benchmark::Counter(
      kSteps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["modes"] = static_cast<double>(op.modes());
}

struct Case {
  const char* label;
  OperatorKind kind;
  double order;
  bool from_velocity;
};

constexpr Case kCases[] = {
    {"I^0.106", OperatorKind::kIntegral, 0.106, false},  // Rezali et al. Table 2: λ
    {"I^0.5", OperatorKind::kIntegral, 0.5, false},
    {"D^0.5(e)", OperatorKind::kDerivative, 0.5, false},
    {"D^0.99(edot)", OperatorKind::kDerivative, 0.99, true},  // Table 2: μ, = I^0.01 ė
    {"D^1.5(edot)", OperatorKind::kDerivative, 1.5, true},    // = L1 D^0.5 ė
};

fopid::FractionalOperator make(const Case& c, Method m) {
  if (c.from_velocity) return fopid::make_velocity_derivative(c.order, m, kStep, kHorizon);
  return fopid::make_operator(
      {.kind = c.kind, .order = c.order, .method = m, .step = kStep, .horizon = kHorizon});
}

const bool kRegistered = [] {
  for (Method m : {Method::kSoe, Method::kOustaloup, Method::kRefinedOustaloup, Method::kDirect,
                   Method::kGrunwaldLetnikov}) {
    for (const Case& c : kCases) {
      const std::string name = "step/" + std::string(fopid::to_string(m)) + "/" + c.label;
      benchmark::RegisterBenchmark(name.c_str(), run, make(c, m))->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}();

// Six channels through one soe quadrature (what FopidLaw runs for a six-joint arm with one λ,
// one μ): per_step is per channel, to compare with the soe column above.
void run_batch(benchmark::State& state, const fopid::FractionalOperator& prototype) {
  constexpr int kChannels = 6;
  const std::vector<double>& x = input_signal();
  double in[kChannels], out[kChannels];
  for (auto _ : state) {
    fopid::SoeQuadratureBatch batch(*prototype.bare_soe(), kChannels);
    double acc = 0.0;
    for (double v : x) {
      for (int c = 0; c < kChannels; ++c) in[c] = v + 0.1 * c;
      batch.step(in, out);
      for (int c = 0; c < kChannels; ++c) acc += out[c];
    }
    benchmark::DoNotOptimize(acc);
  }
  state.counters["per_step"] =
      benchmark::Counter(kSteps * kChannels, benchmark::Counter::kIsIterationInvariantRate |
                                                 benchmark::Counter::kInvert);
  state.counters["modes"] = static_cast<double>(prototype.modes());
}

const bool kBatchRegistered = [] {
  for (const Case& c : {kCases[0], kCases[3]}) {  // Table 2's λ and μ
    const std::string name = std::string("step/soe-batch6/") + c.label;
    benchmark::RegisterBenchmark(name.c_str(), run_batch, make(c, Method::kSoe))
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

void BM_SoeKernelBuild(benchmark::State& state) {
  const double alpha = static_cast<double>(state.range(0)) / 1000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fopid::SoeKernel::build(alpha, kStep, kHorizon, 1e-10).size());
  }
}
BENCHMARK(BM_SoeKernelBuild)->Arg(106)->Arg(500)->Arg(990)->Unit(benchmark::kMillisecond);

}  // namespace
