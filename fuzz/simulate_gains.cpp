// Harness: bytes -> FOPID gains, operator options and a short horizon on the planar 2R arm
// (scenarios/tune_quick.yaml) -> fopid::simulate.
//
// Input layout (missing bytes read as 0):
//   byte 0: bit 0 — gains are raw little-endian doubles (any bit pattern: NaN, ±inf, huge,
//           negative, subnormal) instead of scaled; bits 1-3 — method (mod 5); bit 4 —
//           derivative input signal (else velocity); bit 5 — Riemann-Liouville (with signal);
//           bit 6 — per-joint gains (else the same gains on both joints)
//   byte 1: horizon, 0.005 + byte/255 · 0.195 s (5 .. 200 control steps)
//   byte 2: initial offset, (byte − 128) / 64 rad on both joints
//   then per joint (one or two): kp, ki, kd, λ, μ — 8 bytes each when raw, else 2 bytes each:
//           kp, ki, kd = 10^(8 u − 3) with u = v / 65535 (v = 0 gives 0), λ = (v + 1) / 65536,
//           μ = 2 (v + 1) / 65538.
// Valid gains must give finite metrics, or a diverged run with a finite cost; invalid gains
// (fopid::validate refuses them) must make simulate() throw std::invalid_argument.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <span>
#include <string>

#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "harnesses.hpp"

#ifndef FOPID_FUZZ_SOURCE_DIR
#error "FOPID_FUZZ_SOURCE_DIR (the repository root) must be defined"
#endif

namespace fopid::fuzz {
namespace {

[[noreturn]] void fail(const std::string& what) {
  invariant_broken("simulate_gains", what);
}

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() {
    const unsigned lo = byte();
    return static_cast<std::uint16_t>(lo | (unsigned{byte()} << 8));
  }
  double raw_double() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= std::uint64_t{byte()} << (8 * i);
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

double scaled_gain(std::uint16_t v) {
  return v == 0 ? 0.0 : std::pow(10.0, 8.0 * (v / 65535.0) - 3.0);
}

bool all_finite(const JointVector& v) {
  return v.allFinite();
}

}  // namespace

int simulate_gains(const std::uint8_t* data, std::size_t size) {
  static const Scenario base =
      load_scenario(std::filesystem::path(FOPID_FUZZ_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  const int n = base.dof();
  Bytes in(data, size);
  const std::uint8_t flags = in.byte();
  const bool raw = flags & 1;
  // Every registered method (fractional.hpp); the byte picks one, so a new method is fuzzed
  // as soon as it is registered.
  const std::span<const MethodDescription> methods = registered_methods();
  Scenario sc = base;
  sc.operators.method = methods[((flags >> 1) & 7) % methods.size()].method;
  sc.operators.derivative_input =
      (flags & 16) ? DerivativeInput::kSignal : DerivativeInput::kVelocity;
  sc.operators.definition =
      ((flags & 16) && (flags & 32)) ? Definition::kRiemannLiouville : Definition::kCaputo;
  const bool per_joint = flags & 64;
  const long steps = 5 + std::lround(in.byte() / 255.0 * 195.0);
  sc.horizon = static_cast<double>(steps) * sc.control_period;
  sc.operators.horizon = sc.horizon + sc.control_period;
  sc.initial_offset = JointVector::Constant(n, (in.byte() - 128) / 64.0);

  Gains gains = Gains::uniform(n, 0.0, 0.0, 0.0, 0.5, 0.5);
  for (int i = 0; i < n; ++i) {
    if (i > 0 && !per_joint) {
      gains.kp(i) = gains.kp(0), gains.ki(i) = gains.ki(0), gains.kd(i) = gains.kd(0);
      gains.lambda(i) = gains.lambda(0), gains.mu(i) = gains.mu(0);
      continue;
    }
    if (raw) {
      gains.kp(i) = in.raw_double(), gains.ki(i) = in.raw_double(), gains.kd(i) = in.raw_double();
      gains.lambda(i) = in.raw_double(), gains.mu(i) = in.raw_double();
    } else {
      gains.kp(i) = scaled_gain(in.u16());
      gains.ki(i) = scaled_gain(in.u16());
      gains.kd(i) = scaled_gain(in.u16());
      gains.lambda(i) = (in.u16() + 1.0) / 65536.0;
      gains.mu(i) = 2.0 * (in.u16() + 1.0) / 65538.0;
    }
  }

  bool gains_valid = true;
  try {
    validate(gains, n);
  } catch (const std::invalid_argument&) {
    gains_valid = false;
  }
  if (!gains_valid) {
    try {
      (void)simulate(sc, gains);
    } catch (const std::invalid_argument&) {
      return 0;
    }
    fail("simulate() accepted gains that validate() refuses");
  }
  // Operator options the scenario loader would refuse (e.g. an Oustaloup band above Nyquist)
  // are not simulated: the loader guarantees they never reach simulate().
  try {
    for (int i = 0; i < n; ++i) {
      validate(OperatorSpec{.kind = OperatorKind::kIntegral,
                            .order = gains.lambda(i),
                            .method = sc.operators.method,
                            .step = sc.control_period,
                            .horizon = sc.operators.horizon,
                            .epsilon = sc.operators.epsilon});
      validate(OperatorSpec{.kind = OperatorKind::kDerivative,
                            .order = gains.mu(i),
                            .method = sc.operators.method,
                            .step = sc.control_period,
                            .horizon = sc.operators.horizon,
                            .epsilon = sc.operators.epsilon,
                            .definition = sc.operators.definition});
    }
  } catch (const std::invalid_argument&) {
    return 0;
  }

  const SimulationResult r = simulate(sc, gains);
  const Metrics& m = r.metrics;
  if (!std::isfinite(m.cost)) fail("cost is not finite");
  if (m.diverged) {
    if (m.divergence_reason.empty()) fail("diverged without a reason");
    if (!(m.divergence_time >= 0.0 && m.divergence_time <= sc.horizon + 1e-9)) {
      fail("divergence time outside the run");
    }
    return 0;
  }
  if (!std::isfinite(m.itae) || !std::isfinite(m.iae) || !std::isfinite(m.ise) ||
      !std::isfinite(m.itse) || !std::isfinite(m.energy)) {
    fail("a metric is not finite on a run that did not diverge");
  }
  if (!all_finite(m.max_abs_error) || !all_finite(m.settling_time) ||
      !all_finite(m.peak_torque_commanded) || !all_finite(m.peak_torque_applied) ||
      !all_finite(m.saturated_time)) {
    fail("a per-joint metric is not finite on a run that did not diverge");
  }
  if (m.cost != m.itae) fail("cost differs from ITAE on a run that did not diverge");
  if (r.steps != steps) fail("steps simulated differ from the horizon");
  return 0;
}

}  // namespace fopid::fuzz
