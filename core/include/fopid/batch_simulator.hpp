// Batched simulation: W candidate gain sets of one scenario advance together in one loop, one
// candidate per SIMD lane (W = 2 with SSE2, 4 with AVX2, 8 with AVX-512 doubles), for a
// tuner's population.
//
// What it is
//   The loop of simulate() (simulator.hpp) on xsimd batches: the plant (RK4, LDLᵀ) is the same
//   template as the scalar one (core/src/plant.hpp), the generated dynamics run on batches
//   (RobotDynamics::mass_and_bias_batch), the operators of each lane run with that lane's
//   coefficients (soe kernels with fewer modes padded with zero modes), and saturation, divergence,
//   settling and the metrics are per lane (a lane that has diverged is finished and masked; the
//   batch stops when every lane has). Compaction: when at most half of a group's lanes still
//   run, they go on together on the next narrower instruction set (8 → 4 → 2 lanes), so that
//   ended lanes stop costing. Each lane performs the scalar loop's operations in the same
//   order, and the generated dynamics compute sin and cos of a batch as of doubles, so its
//   results are simulate()'s bit for bit (tested:
//   docs/simulator.md, "Batched simulation").
//
// Coverage (batch_supported): a candidate runs in a lane for any number of joints (the loop is
// unrolled for 6 and sized at run time otherwise, as simulate()'s), with or without anti-windup
// (each lane's integrator input by the registry's own function), with clean or differentiated
// velocity measurements (VelocitySensor's filter on lanes), when every joint is in at most one
// sensor-noise channel and the candidate's I^λ and D^μ are each one order for all joints,
// realised as plain soe quadratures or IIR cascades (methods soe, oustaloup and
// refined-oustaloup) or as the integer PID's operators (λ = 1: the trapezoidal integral; μ = 1:
// ė itself, or the backward difference of e), with D^μ from the measured velocity or, Caputo,
// soe and μ <= 1, from the signal e. A group of lanes runs one form per term, so the call sorts
// the candidates into groups by form. Anything else (methods direct and gl, what needs its input
// or output conditioned: Riemann–Liouville derivatives of e, Oustaloup filters on e or of
// orders μ > 1, per-joint orders ...) is simulated by simulate() in the same call: the results
// are the same either way.
//
// Instruction sets: the lane loop is compiled for SSE2 (the x86-64 baseline), AVX2 and
// AVX-512F, and chosen at run time among those the processor supports
// (supported_simd_archs()); the environment variable FOPID_SIMD=sse2|avx2|avx512 caps the
// choice (benchmarks, tests). No fused multiply-add anywhere (a lane must round as the scalar
// loop does).
//
// Usage
//   std::vector<fopid::Gains> candidates = ...;
//   const std::vector<fopid::SimulationResult> r = fopid::simulate_batch(sc, candidates);
//   r[i].metrics.cost  // as simulate(sc, candidates[i]).metrics.cost
//
// simulate_batch validates like simulate() (ScenarioError, std::invalid_argument naming the
// gain); it reads the scenario only and can run on many threads at once. It allocates per call
// (the lanes' operator states, the results), not per step.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fopid/simulator.hpp"

namespace fopid {

// What a simulate_batch call did with its lanes (tests, benchmarks).
struct BatchStats {
  int groups = 0;       // groups of lanes started (a compaction continues its group)
  int compactions = 0;  // times a group's running lanes moved to a narrower instruction set
  long lane_steps = 0;  // Σ over the lane loops of lanes × control steps, ended lanes included
};

struct BatchOptions {
  // Lanes per batch: 0 = the widest the processor supports (default_batch_lanes()); 1 = every
  // candidate through simulate(); 2, 4, 8 = SSE2, AVX2, AVX-512 (std::invalid_argument if the
  // processor lacks it or the value is none of these).
  int lanes = 0;
  // Prebuilt banks, one per candidate (or empty); an entry that is null or does not match its
  // candidate is rebuilt, as in simulate().
  std::span<const OperatorBank* const> operators{};
  bool record = false;          // fill SimulationResult::log
  int decimation = 0;           // log every n-th sample; 0 = scenario's choice
  BatchStats* stats = nullptr;  // when set, receives what the call did
};

// One result per candidate, in order, each equal to simulate(scenario, gains[i], ...)'s (see
// above for the tolerance).
std::vector<SimulationResult> simulate_batch(const Scenario& scenario, std::span<const Gains> gains,
                                             const BatchOptions& options = {});

// True if `gains` with `bank` (built for them and the scenario's operators) can run in a lane
// of `scenario` (the Coverage rules above).
bool batch_supported(const Scenario& scenario, const Gains& gains, const OperatorBank& bank);

// The instruction sets the lane loop was compiled for and the processor runs, narrowest first,
// capped by FOPID_SIMD when set (std::invalid_argument for an unknown name).
std::vector<SimdArch> supported_simd_archs();
// simd_lanes of the widest supported instruction set.
int default_batch_lanes();
std::string_view to_string(SimdArch arch);  // "sse2", "avx2", "avx512"
std::optional<SimdArch> parse_simd_arch(std::string_view name);

}  // namespace fopid
