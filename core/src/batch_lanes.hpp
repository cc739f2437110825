// The batched loop's entry points per instruction set (batch_simulator_<arch>.cpp) and what
// the dispatcher (batch_simulator.cpp) hands them. Internal to the core.
#pragma once

#include <memory>

#include "fopid/controller.hpp"
#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"

namespace fopid::detail {

// One lane: a candidate's gains and its operator bank (batch_supported for both).
struct LaneJob {
  const Gains* gains = nullptr;
  const OperatorBank* bank = nullptr;
};

// Per-lane bookkeeping of the batched loop (divergence checks, metrics, log, results) in plain
// double arrays, lane-interleaved (x[i W + l]). Compiled for the baseline (batch_simulator.cpp):
// a per-instruction-set file must emit no inline function that the baseline code shares (the
// linker keeps one copy of each, which must not be an AVX-512 one), so the Eigen and standard
// library work on results lives here, behind a pointer.
class LaneBook {
 public:
  LaneBook(const Scenario& sc, const SimulationOptions& options, int lanes, SimulationResult* out);
  ~LaneBook();
  LaneBook(const LaneBook&) = delete;
  LaneBook& operator=(const LaneBook&) = delete;

  int active() const;
  // The true error's checks at t (simulate()'s order) and add_error for the lanes still running.
  void check_state(double t, const double* q, const double* qd, const double* e);
  // A log row per running lane when the options record this step.
  void log(long k, double t, const double* q, const double* qd, const double* q_desired,
           const double* e, const double* tau_cmd, const double* tau, const double* qm);
  void finish_all(double t);  // the last step: every running lane ends undiverged
  // add_step and the commanded-torque check.
  void add_step(double t, const double* tau_cmd, const double* tau, const double* qd);
  // After the plant step of step k: steps = k + 1; failed[l] != 0: M not positive definite.
  void plant_done(long k, double t, const double* failed);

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
