// The batched loop's entry points per instruction set (batch_simulator_<arch>.cpp) and what
// the dispatcher (batch_simulator.cpp) hands them. Internal to the core.
#pragma once

#include <cstddef>
#include <memory>

#include "fopid/controller.hpp"
#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"

namespace fopid::detail {

// How the batched loop runs one term (I^λ or D^μ) of a lane, every joint alike
// (batch_supported): SoeQuadratureBatch's recursion, λ = 1's trapezoidal integral, μ = 1's
// identity on the measured ė or backward difference of e (the integer PID's operators,
// fractional.hpp), or the Oustaloup methods' IIR cascade (fractional_oustaloup.hpp).
enum class TermForm { kSoe, kTrapezoid, kIdentity, kDifference, kIir };
inline constexpr int kTermForms = 5;

// One lane: a candidate's gains and its operator bank (batch_supported for both), and the forms
// of its two terms, the same on every lane of a group (the dispatcher groups by form).
struct LaneJob {
  const Gains* gains = nullptr;
  const OperatorBank* bank = nullptr;
  TermForm integral = TermForm::kSoe;
  TermForm derivative = TermForm::kSoe;
  double integral_step = 0.0;    // kTrapezoid: the integrator's h [s]
  double derivative_step = 0.0;  // kDifference: the difference's h [s]
};

// The widest group of lanes (AVX-512: 8 doubles).
constexpr int kMaxLanes = 8;

// One lane's metric accumulators as the batched loop keeps them (the state of a
// MetricsAccumulator, metrics.cpp), handed over when the lane ends or moves to another group.
struct LaneMetrics {
  double itae, iae, ise, itse, energy;
  double max_abs_error[kMaxDof], last_outside[kMaxDof], outside_now[kMaxDof];
  double peak_commanded[kMaxDof], peak_applied[kMaxDof], saturated_time[kMaxDof];
  double torque_excess[kMaxDof];
  double previous_abs, previous_sq;  // Σ|e_i|, Σe_i² at the previous sample (trapezoid rule)
};

// Compaction: when at most half of a group's lanes still run, the loop stops between two
// control steps and the dispatcher (batch_simulator.cpp) restarts the running lanes on the
// narrowest instruction set that holds them, so that ended lanes stop costing. What crosses
// from one instruction set's loop to another's is in plain arrays (the types below): a batch
// type exists only in its own instruction set's file.

// The IIR cascade's state per section and channel: x1, x2, y1, y2.
inline constexpr std::size_t kIirStatePerSection = 4;

// One term (I^λ or D^μ) of one lane: the input at the previous step (soe, trapezoid and
// backward difference), the trapezoid's running sum, and in z (storage: the dispatcher's) the
// soe state Z[mode][channel] over the lane's own modes (the zero modes a group appends to
// shorter kernels stay zero) or the IIR cascade's state [section][channel][x1, x2, y1, y2].
struct TermCarry {
  double prev[kMaxDof];
  double sum[kMaxDof];
  double* z = nullptr;
};

// One candidate's loop state between two control steps.
struct LaneCarry {
  double q[kMaxDof], qd[kMaxDof];
  TermCarry integral, derivative;
  double excess_torque[kMaxDof], excess_accel[kMaxDof];        // anti-windup: the last step's clamp
  double velocity_previous[kMaxDof], velocity_state[kMaxDof];  // per VelocityFilters entry
  LaneMetrics metrics;
  bool running = false;  // the lane had not ended when its loop stopped to compact
};

// What the lanes of a group share between two control steps.
struct GroupCarry {
  bool resumed = false;  // false: step 0 from the scenario's initial state
  long k = 0;            // in: the step to resume at; out: the step at which the loop stopped
  bool integral_started = false, derivative_started = false;
  bool metrics_started = false;  // a previous sample exists (MetricsAccumulator)
  double metrics_previous_t = 0.0;
  bool velocity_started = false;  // the velocity filters have their first sample
};

// The differentiated velocity measurements of the scenario (VelocitySensor::filters), in plain
// arrays for the lane loops: q̇_m,j = the filtered backward difference of q_m,j.
struct VelocityFilters {
  int count = 0;
  int joint[kMaxDof] = {};
  double alpha[kMaxDof] = {};
  double h = 0.0;  // s, the control period
};

// The results side of the batched loop (lane ends, log rows) in plain double arrays,
// lane-interleaved (x[i W + l]). Compiled for the baseline (batch_simulator.cpp): a
// per-instruction-set file must emit no inline function that the baseline code shares (the
// linker keeps one copy of each, which must not be an AVX-512 one), so the Eigen and standard
// library work on results lives here, behind a pointer.
class LaneBook {
 public:
  // out[l]: where lane l's result goes (a result as default-constructed, or one a previous
  // group of the same run filled so far); null for a padding lane, ended from the start.
  LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes,
           SimulationResult* const* out);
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
           const double* e, const double* tau_cmd, const double* tau, const double* qm,
           const double* qdm);
  // After the plant step of step k: steps = k + 1 for the running lanes.
  void plant_done(long k);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One call of a lane loop, W = simd_lanes(arch) lanes; each array has W entries.
struct LaneGroup {
  const LaneJob* jobs;
  // Where each lane's result goes; null for a padding lane (a copy of a running lane's job and
  // state that fills the width, its results dropped).
  SimulationResult* const* out;
  // Each lane's state: read when at->resumed, written for the running lanes when the loop
  // stops to compact.
  LaneCarry* const* carry;
  GroupCarry* at;
  NoiseGenerator* noise;  // the run's sensor noise, sequential: it goes on from group to group
  const VelocityFilters* velocity;
  // The loop stops to compact when at most this many lanes run (0: never): the width of the
  // next narrower instruction set the processor runs.
  int compact_at = 0;
};

// The loop for W lanes: each lane's result as simulate()'s for its job. True if it stopped to
// compact (the running lanes' state in their carry, *at where to resume), false when every lane
// has ended.
bool run_batch_sse2(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options);
bool run_batch_avx2(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options);
bool run_batch_avx512(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options);

}  // namespace fopid::detail
