// Torque disturbances and reproducible sensor noise.
#include "fopid/disturbance.hpp"

#include "step_formulas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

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

double velocity_cutoff(const SensorNoise& spec, double control_period) {
  return spec.velocity_cutoff_hz > 0.0 ? spec.velocity_cutoff_hz : 0.1 / control_period;
}

std::string velocity_measurement_violation(const std::vector<SensorNoise>& specs, int dof,
                                           double control_period) {
  const double nyquist = 0.5 / control_period;
  std::vector<double> cutoff(static_cast<std::size_t>(std::max(dof, 0)), 0.0);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const SensorNoise& s = specs[i];
    const std::string key = "noise[" + std::to_string(i) + "]";
    if (s.velocity != VelocityMeasurement::kClean &&
        s.velocity != VelocityMeasurement::kDifferentiated) {
      return key + ".velocity: not a velocity measurement";
    }
    if (!(s.velocity_cutoff_hz >= 0.0) || !std::isfinite(s.velocity_cutoff_hz)) {
      return key + ".velocity_cutoff: must be > 0 (or 0 for the default 1 / (10 h)) and finite";
    }
    if (s.velocity != VelocityMeasurement::kDifferentiated) continue;
    const double f = velocity_cutoff(s, control_period);
    if (f > nyquist * (1.0 + 1e-12)) {
      std::ostringstream m;
      m << key << ".velocity_cutoff: " << f << " Hz is above the Nyquist frequency " << nyquist
        << " Hz of the control period";
      return m.str();
    }
    for (int j : s.joints) {
      if (j < 0 || j >= dof) continue;
      double& c = cutoff[static_cast<std::size_t>(j)];
      if (c != 0.0 && c != f) {
        std::ostringstream m;
        m << key << ".velocity_cutoff: joint " << j + 1
          << " is differentiated by an earlier entry with another cut-off (" << c << " Hz)";
        return m.str();
      }
      c = f;
    }
  }
  return "";
}

VelocitySensor::VelocitySensor(const std::vector<SensorNoise>& specs, int dof,
                               double control_period)
    : h_(control_period) {
  std::vector<bool> seen(static_cast<std::size_t>(std::max(dof, 0)), false);
  for (const SensorNoise& spec : specs) {
    if (spec.velocity != VelocityMeasurement::kDifferentiated) continue;
    const double alpha = -std::expm1(-2.0 * std::numbers::pi *
                                     velocity_cutoff(spec, control_period) * control_period);
    for (int joint : spec.joints) {
      if (joint < 0 || joint >= dof || seen[static_cast<std::size_t>(joint)]) continue;
      seen[static_cast<std::size_t>(joint)] = true;
      channels_.push_back({.joint = joint, .alpha = alpha});
    }
  }
}

std::vector<VelocitySensor::Filter> VelocitySensor::filters() const {
  std::vector<Filter> out;
  for (const Channel& c : channels_) out.push_back({c.joint, c.alpha});
  return out;
}

void VelocitySensor::measure(const JointVector& q_measured, const JointVector& qd_true,
                             JointVector& qd_measured) {
  qd_measured = qd_true;
  for (Channel& c : channels_) {
    const double q = q_measured(c.joint);
    if (!started_) {
      c.state = qd_true(c.joint);  // settled before the run: y_0 = q̇(0)
    } else {
      c.state = detail::filtered_velocity(c.state, q, c.previous, c.alpha, h_);
    }
    c.previous = q;
    qd_measured(c.joint) = c.state;
  }
  started_ = true;
}

}  // namespace fopid
