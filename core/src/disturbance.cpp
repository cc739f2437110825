// Torque disturbances and reproducible sensor noise.
#include "fopid/disturbance.hpp"

#include <cmath>
#include <numbers>

namespace fopid {

namespace {
long to_step(double t, double h) {
  return std::lround(t / h);
}
}  // namespace

void disturbance_torque(const std::vector<TorqueDisturbance>& disturbances, long step,
                        double control_period, JointVector& tau_d) {
  tau_d.setZero();
  for (const TorqueDisturbance& d : disturbances) {
    const long first = to_step(d.start, control_period);
    const long last = d.shape == DisturbanceShape::kPulse
                          ? first + std::max(1L, to_step(d.width, control_period))
                          : std::numeric_limits<long>::max();
    if (step >= first && step < last) tau_d += d.torque;
  }
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

NormalStream::NormalStream(std::uint64_t seed) : engine_(seed) {}

double NormalStream::uniform_open() {
  // 53 random bits -> (0, 1): (k + 0.5) / 2^53.
  const std::uint64_t k = engine_() >> 11;
  return (static_cast<double>(k) + 0.5) * 0x1.0p-53;
}

double NormalStream::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(uniform_open()));
  const double theta = 2.0 * std::numbers::pi * uniform_open();
  spare_ = r * std::sin(theta);
  has_spare_ = true;
  return r * std::cos(theta);
}

NoiseGenerator::NoiseGenerator(const std::vector<SensorNoise>& specs, int dof,
                               double control_period, std::uint64_t seed) {
  std::uint64_t index = 0;
  for (const SensorNoise& spec : specs) {
    for (int joint : spec.joints) {
      if (joint < 0 || joint >= dof) continue;
      ++index;
      const double alpha =
          spec.cutoff_hz > 0.0
              ? -std::expm1(-2.0 * std::numbers::pi * spec.cutoff_hz * control_period)
              : 1.0;
      Channel c{.joint = joint,
                .std_dev = spec.std_dev(joint),
                .first = to_step(spec.start, control_period),
                .last = to_step(spec.end, control_period),
                .alpha = alpha,
                // y_n = (1-α) y_{n-1} + α s w_n has stationary variance α s² / (2 − α).
                .input_scale = std::sqrt((2.0 - alpha) / alpha),
                .normal = NormalStream(splitmix64(seed + 0x9E3779B97F4A7C15ull * index))};
      channels_.push_back(std::move(c));
    }
  }
}

void NoiseGenerator::add(long step, JointVector& q_measured) {
  for (Channel& c : channels_) {
    if (step < c.first || step >= c.last) continue;
    const double w = c.normal.next();
    if (!c.started) {
      c.state = w;  // stationary start
      c.started = true;
    } else {
      c.state += c.alpha * (c.input_scale * w - c.state);
    }
    q_measured(c.joint) += c.std_dev * c.state;
  }
}

}  // namespace fopid
