// External torque disturbances τ_d of eq. (1), sensor noise on the position measurement
// (Rezali et al. 2023, section 4.2: an impulse at t = 5 s; noise on joint 1 from 5 s to 7 s)
// and the velocity measurement (clean, or differentiated from the noisy position).
//
// What it is for
//   * TorqueDisturbance: a pulse (height per joint, width) or a step (height per joint from a
//     start time) added to the applied torque: M q̈ + C q̇ + G + F = τ + τ_d. The controller does
//     not know τ_d (eq. (12)'s −τ_d term is the ideal, known-disturbance case; not used).
//     Disturbances are sampled at the control instants and held over each control period, like
//     the commanded torque (zero-order hold), so the integrator never steps across an edge.
//   * SensorNoise: seeded Gaussian noise of a given standard deviation added to the measured
//     positions of chosen joints while start <= t < end. Optional band limiting by a
//     first-order low-pass of cut-off `cutoff_hz`; the white input is scaled so that the
//     stationary standard deviation of the measured noise is `std` either way, and the filter
//     starts from a stationary draw.
//   * The velocity measurement of a noise entry's joints (SensorNoise::velocity): `clean`
//     (default, the paper's: q̇_m = q̇, the noise reaches the position only) or
//     `differentiated`, as an encoder-based drive measures it: the filtered backward difference
//     of the measured (noisy) position, for the whole run (the noise itself only in its window):
//       d_k = (q_m[k] − q_m[k−1]) / h,   y_k = y_{k−1} + α (d_k − y_{k−1}),
//       α = 1 − e^(−2π f_c h),
//     the exact (zero-order-hold) discretisation of the low-pass 1 / (1 + s / (2π f_c)) fed the
//     mean velocity d_k of [t_{k−1}, t_k] (not Tustin; the same form as the noise filter), unit
//     DC gain, started at y_0 = q̇(0) (the drive's estimate has settled before the run).
//     f_c (`velocity_cutoff_hz`) defaults to 1 / (10 h): 100 Hz at h = 1 ms, a fifth of Nyquist.
//     VelocitySensor applies it.
//
// Reproducibility: every stream is std::mt19937_64 (its output sequence is fixed by the C++
// standard) seeded with splitmix64(seed + 0x9E37… · (1 + source index)), and normal deviates come
// from our own Box–Muller transform on 53-bit uniforms (NormalStream), not from
// std::normal_distribution, whose algorithm differs between standard libraries. Same seed and
// scenario ⇒ the same numbers on every platform with IEEE doubles and the same libm.
//
// Usage: the simulator builds one NoiseGenerator per run from the specs; see simulator.hpp.
// Times are turned into control-step indices with round(t / h) (so 5 s is exactly step 5000 at
// h = 1 ms). Joint indices are 0-based here; scenario files use 1-based joint numbers.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fopid/dynamics.hpp"

namespace fopid {

enum class DisturbanceShape { kPulse, kStep };

struct TorqueDisturbance {
  DisturbanceShape shape = DisturbanceShape::kPulse;
  double start = 5.0;    // s
  double width = 0.05;   // s, pulse only (active on [start, start + width))
  JointVector torque{};  // N·m per joint (height)
};

// How the velocity of a noise entry's joints is measured (see the header comment).
enum class VelocityMeasurement { kClean, kDifferentiated };

struct SensorNoise {
  std::vector<int> joints{};  // 0-based joint indices
  JointVector std_dev{};      // rad, per joint of the robot (only `joints` are used)
  double start = 5.0;         // s
  double end = 7.0;           // s
  double cutoff_hz = 0.0;     // first-order low-pass cut-off, Hz; 0 = white at the control rate
  VelocityMeasurement velocity = VelocityMeasurement::kClean;
  double velocity_cutoff_hz = 0.0;  // Hz, differentiated only; 0 = 1 / (10 h)
};

// The velocity filter's cut-off of `spec` in Hz (its own, or the default 1 / (10 h)).
double velocity_cutoff(const SensorNoise& spec, double control_period);
// Why the specs' velocity measurement cannot run, e.g. "noise[1].velocity_cutoff: 600 Hz is
// above the Nyquist frequency 500 Hz", or an empty string. Checks a cut-off in (0, 1 / (2h)]
// (or 0, the default) for differentiated entries and one cut-off per differentiated joint.
std::string velocity_measurement_violation(const std::vector<SensorNoise>& specs, int dof,
                                           double control_period);

// Sum of the disturbances active at control step n (time n h), into `tau_d`.
void disturbance_torque(const std::vector<TorqueDisturbance>& disturbances, long step,
                        double control_period, JointVector& tau_d);

// Standard normal deviates: Box–Muller on std::mt19937_64, independent of the standard library's
// distributions (see the header comment).
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed);
  double next();

 private:
  double uniform_open();  // in (0, 1)
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// splitmix64 (Steele, Lea & Flood 2014): decorrelates nearby seeds.
std::uint64_t splitmix64(std::uint64_t x);

// The noise of all SensorNoise specs of a run, stepped once per control period.
class NoiseGenerator {
 public:
  NoiseGenerator(const std::vector<SensorNoise>& specs, int dof, double control_period,
                 std::uint64_t seed);
  // Adds the noise of control step n to the measured positions.
  void add(long step, JointVector& q_measured);

 private:
  struct Channel {
    int joint = 0;
    double std_dev = 0.0;
    long first = 0, last = 0;  // active steps [first, last)
    double alpha = 1.0;        // low-pass coefficient (1 = white)
    double input_scale = 1.0;  // keeps the stationary std at std_dev
    double state = 0.0;
    bool started = false;
    NormalStream normal;
  };
  std::vector<Channel> channels_;
};

// The measured velocity of a run (see the header comment): the true q̇ on clean joints, the
// filtered backward difference of q_m on differentiated ones. Stepped once per control period.
class VelocitySensor {
 public:
  // The specs must pass velocity_measurement_violation (simulate() checks it).
  VelocitySensor(const std::vector<SensorNoise>& specs, int dof, double control_period);
  // True if some joint's velocity is differentiated (else q̇_m = q̇ and measure need not run).
  bool active() const { return !channels_.empty(); }
  // q̇_m at the next control step from q_m (noise included) and the true q̇.
  void measure(const JointVector& q_measured, const JointVector& qd_true, JointVector& qd_measured);

  // The differentiated joints in the order measure() filters them, with their filter
  // coefficient α = 1 − e^(−2π f_c h) (the batched simulation runs the same filter on lanes).
  struct Filter {
    int joint = 0;
    double alpha = 1.0;
  };
  std::vector<Filter> filters() const;
  double control_period() const { return h_; }

 private:
  struct Channel {
    int joint = 0;
    double alpha = 1.0;   // 1 − e^(−2π f_c h)
    double previous = 0;  // q_m[k−1]
    double state = 0;     // y_{k−1}
  };
  std::vector<Channel> channels_;
  double h_ = 1e-3;  // s
  bool started_ = false;
};

}  // namespace fopid
