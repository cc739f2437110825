// The batched loop's entry points per instruction set (batch_simulator_<arch>.cpp) and what
// the dispatcher (batch_simulator.cpp) hands them. Internal to the core.
#pragma once

#include <memory>

#include "fopid/controller.hpp"
#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"

namespace fopid::detail {

// How the batched loop runs one term (I^λ or D^μ) of a lane, every joint alike
// (batch_supported): SoeQuadratureBatch's recursion, λ = 1's trapezoidal integral, or μ = 1's
// identity on the measured ė (the integer PID's operators, fractional.hpp).
enum class TermForm { kSoe, kTrapezoid, kIdentity };

// One lane: a candidate's gains and its operator bank (batch_supported for both), and the forms
// of its two terms, the same on every lane of a group (the dispatcher groups by form).
struct LaneJob {
  const Gains* gains = nullptr;
  const OperatorBank* bank = nullptr;
  TermForm integral = TermForm::kSoe;
  TermForm derivative = TermForm::kSoe;
  double integral_step = 0.0;  // kTrapezoid: the integrator's h [s]
};

// One lane's metric accumulators as the batched loop keeps them (the state of a
// MetricsAccumulator, metrics.cpp), handed over when the lane ends.
struct LaneMetrics {
  double itae, iae, ise, itse, energy;
  double max_abs_error[kMaxDof], last_outside[kMaxDof], outside_now[kMaxDof];
  double peak_commanded[kMaxDof], peak_applied[kMaxDof], saturated_time[kMaxDof];
  double torque_excess[kMaxDof];
};

// The results side of the batched loop (lane ends, log rows) in plain double arrays,
// lane-interleaved (x[i W + l]). Compiled for the baseline (batch_simulator.cpp): a
// per-instruction-set file must emit no inline function that the baseline code shares (the
// linker keeps one copy of each, which must not be an AVX-512 one), so the Eigen and standard
// library work on results lives here, behind a pointer.
class LaneBook {
 public:
  LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes, SimulationResult* out);
  ~LaneBook();
  LaneBook(const LaneBook&) = delete;
  LaneBook& operator=(const LaneBook&) = delete;

  int active() const;
  bool done(int lane) const;
  // Lane `lane` ends at end_time (reason null: not diverged) with these accumulators (as
  // MetricsAccumulator::finish).
  void finish(int lane, double end_time, const char* reason, const LaneMetrics& m);
  // A log row per running lane when the options record step k.
  void log(long k, double t, const double* q, const double* qd, const double* q_desired,
           const double* e, const double* tau_cmd, const double* tau, const double* qm);
  // After the plant step of step k: steps = k + 1 for the running lanes.
  void plant_done(long k);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// simd_lanes(arch) jobs in, as many results out (each lane: simulate()'s result for its job).
void run_batch_sse2(const Scenario& sc, const LaneJob* jobs, const SimulationOptions& options,
                    SimulationResult* out);
void run_batch_avx2(const Scenario& sc, const LaneJob* jobs, const SimulationOptions& options,
                    SimulationResult* out);
void run_batch_avx512(const Scenario& sc, const LaneJob* jobs, const SimulationOptions& options,
                      SimulationResult* out);

}  // namespace fopid::detail
