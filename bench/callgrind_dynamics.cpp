// Instruction counts of the generated functions, for callgrind (valgrind 3.19 runs no AVX-512
// code and this kind of VM has no hardware counters, so counts come from a baseline-x86-64
// build like this target's):
//
//   valgrind --tool=callgrind --toggle-collect='*calls_of*' --callgrind-out-file=cg.out
//       build/bin/callgrind_dynamics fanuc mass_matrix_and_bias 1000
//
// (one command line), then `callgrind_annotate cg.out | head` or the `summary:` line of cg.out
//
// prints the instructions that valgrind counted inside calls_of(), which calls the function
// `calls` times over 256 random states: divided by `calls` that is the count per call
// (the loop adds about 6 instructions per call). With a fourth argument `--time` it runs 40
// passes of `calls` calls instead and prints the fastest pass in ns per call (the minimum is
// what is least disturbed on a shared machine). Models: fanuc (the checked-in header),
// synthetic_7dof (scripts/synthetic_chain.py 7 --seed 1, a general 7-DoF chain). Besides the
// generated functions, fused_ldlt: mass_matrix_and_bias, then Eigen's LDLᵀ and solve.
#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "fanuc_m710ic70/fanuc_m710ic70.hpp"
#include "synthetic_7dof/synthetic_7dof.hpp"

namespace {

constexpr int kStates = 256;
constexpr int kMaxDof = 7;

struct States {
  double q[kStates][kMaxDof], qd[kStates][kMaxDof];
  double tau[kMaxDof] = {10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0};
  States() {
    std::mt19937_64 rng(2023);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < kStates; ++s) {
      for (int i = 0; i < kMaxDof; ++i) {
        q[s][i] = 2.0 * u(rng);
        qd[s][i] = u(rng);
      }
    }
  }
};

double sink[kMaxDof * kMaxDof + kMaxDof];

// The plant's forward dynamics today (core/src/simulator.cpp): the fused call, then a pivoted
// LDLᵀ of M (Eigen, fixed size) and the solve, qdd = M⁻¹(tau − b).
template <int N>
inline void fused_ldlt(void (*mb)(const double*, const double*, double*, double*), const double* q,
                       const double* qd, const double* tau, double* qdd) {
  Eigen::Matrix<double, N, N, Eigen::RowMajor> m;
  Eigen::Matrix<double, N, 1> b;
  mb(q, qd, m.data(), b.data());
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(m);
  Eigen::Map<Eigen::Matrix<double, N, 1>> out(qdd);
  out = ldlt.solve(Eigen::Map<const Eigen::Matrix<double, N, 1>>(tau) - b);
}

template <int Model, int Function>
[[gnu::noinline]] void calls_of(const States& st, long calls) {
  for (long k = 0; k < calls; ++k) {
    const double* q = st.q[k % kStates];
    const double* qd = st.qd[k % kStates];
    double* out = sink;
    double* b = sink + kMaxDof * kMaxDof;
    if constexpr (Model == 0) {
      namespace d = fanuc_m710ic70;
      if constexpr (Function == 0) d::mass_matrix(q, out);
      if constexpr (Function == 1) d::bias(q, qd, b);
      if constexpr (Function == 2) d::mass_matrix_and_bias(q, qd, out, b);
      if constexpr (Function == 3) d::coriolis_matrix(q, qd, out);
      if constexpr (Function == 4) d::forward_dynamics(q, qd, st.tau, b);
      if constexpr (Function == 5)
        fused_ldlt<d::kDof>(&d::mass_matrix_and_bias<double>, q, qd, st.tau, b);
    } else {
      namespace d = synthetic_7dof;
      if constexpr (Function == 0) d::mass_matrix(q, out);
      if constexpr (Function == 1) d::bias(q, qd, b);
      if constexpr (Function == 2) d::mass_matrix_and_bias(q, qd, out, b);
      if constexpr (Function == 3) d::coriolis_matrix(q, qd, out);
      if constexpr (Function == 4) d::forward_dynamics(q, qd, st.tau, b);
      if constexpr (Function == 5)
        fused_ldlt<d::kDof>(&d::mass_matrix_and_bias<double>, q, qd, st.tau, b);
    }
    asm volatile("" : : "r"(out), "r"(b) : "memory");
  }
}

template <int Model>
bool run(const std::string& function, const States& st, long calls) {
  if (function == "mass_matrix") return calls_of<Model, 0>(st, calls), true;
  if (function == "bias") return calls_of<Model, 1>(st, calls), true;
  if (function == "mass_matrix_and_bias") return calls_of<Model, 2>(st, calls), true;
  if (function == "coriolis_matrix") return calls_of<Model, 3>(st, calls), true;
  if (function == "forward_dynamics") return calls_of<Model, 4>(st, calls), true;
  if (function == "fused_ldlt") return calls_of<Model, 5>(st, calls), true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const bool time = argc == 5 && std::string(argv[4]) == "--time";
  if (argc != 4 && !time) {
    std::fprintf(stderr,
                 "usage: callgrind_dynamics fanuc|synthetic_7dof "
                 "mass_matrix|bias|mass_matrix_and_bias|coriolis_matrix|forward_dynamics|fused_"
                 "ldlt CALLS [--time]\n");
    return 2;
  }
  const std::string model = argv[1], function = argv[2];
  const long calls = std::strtol(argv[3], nullptr, 10);
  const States st;
  double best = 1e300;
  for (int pass = 0; pass < (time ? 40 : 1); ++pass) {
    const auto start = std::chrono::steady_clock::now();
    bool ok = false;
    if (model == "fanuc") ok = run<0>(function, st, calls);
    if (model == "synthetic_7dof") ok = run<1>(function, st, calls);
    if (!ok) {
      std::fprintf(stderr, "callgrind_dynamics: unknown model or function\n");
      return 2;
    }
    const std::chrono::duration<double, std::nano> took = std::chrono::steady_clock::now() - start;
    best = std::min(best, took.count() / static_cast<double>(std::max(calls, 1L)));
  }
  std::printf("%ld calls of %s::%s", calls, model.c_str(), function.c_str());
  if (time) std::printf(": fastest of 40 passes %.1f ns per call", best);
  std::printf("\n");
  return 0;
}
