// Metrics accumulation (definitions in metrics.hpp).
#include "fopid/metrics.hpp"

#include <cmath>

#include "joint_sum.hpp"

namespace fopid {

MetricsAccumulator::MetricsAccumulator(const JointVector& settling_band,
                                       const JointVector& torque_limit, double control_period)
    : band_(settling_band), limit_(torque_limit), h_(control_period) {
  const int n = static_cast<int>(band_.size());
  m_.max_abs_error.setZero(n);
  m_.settling_time.setZero(n);
  m_.peak_torque_commanded.setZero(n);
  m_.peak_torque_applied.setZero(n);
  m_.saturated_time.setZero(n);
  m_.torque_excess.setZero(n);
  last_outside_.setConstant(n, -1.0);
  outside_now_.assign(n, false);
}

void MetricsAccumulator::add_error(double t, const JointVector& e) {
  const int n = static_cast<int>(e.size());
  double abs_e[kMaxDof], sq_e[kMaxDof];
  for (int i = 0; i < n; ++i) {
    abs_e[i] = std::abs(e(i));
    sq_e[i] = e(i) * e(i);
  }
  // |e|₁ and |e|² (the integrands of IAE/ITAE and ISE/ITSE) in the batched loop's order.
  const double abs_sum = detail::joint_sum(abs_e, n);
  const double sq_sum = detail::joint_sum(sq_e, n);
  if (have_previous_) {
    const double dt = t - previous_t_;
    m_.iae += 0.5 * dt * (previous_abs_ + abs_sum);
    m_.ise += 0.5 * dt * (previous_sq_ + sq_sum);
    m_.itae += 0.5 * dt * (previous_t_ * previous_abs_ + t * abs_sum);
    m_.itse += 0.5 * dt * (previous_t_ * previous_sq_ + t * sq_sum);
  }
  have_previous_ = true;
  previous_t_ = t;
  previous_abs_ = abs_sum;
  previous_sq_ = sq_sum;
  for (int i = 0; i < e.size(); ++i) {
    const double a = std::abs(e(i));
    m_.max_abs_error(i) = std::max(m_.max_abs_error(i), a);
    outside_now_[i] = a > band_(i);
    if (outside_now_[i]) last_outside_(i) = t;
  }
}

void MetricsAccumulator::add_step(const JointVector& tau_commanded, const JointVector& tau_applied,
                                  const JointVector& qd) {
  for (int i = 0; i < tau_commanded.size(); ++i) {
    const double c = std::abs(tau_commanded(i));
    const double a = std::abs(tau_applied(i));
    m_.peak_torque_commanded(i) = std::max(m_.peak_torque_commanded(i), c);
    m_.peak_torque_applied(i) = std::max(m_.peak_torque_applied(i), a);
    const double l = limit_(i);
    if (l > 0.0 && c > l) {
      m_.saturated_time(i) += h_;
      const double over = (c - l) / l;
      if (std::isfinite(over)) m_.torque_excess(i) += h_ * over;
    }
    m_.energy += h_ * std::abs(tau_applied(i) * qd(i));
  }
}

Metrics MetricsAccumulator::finish(double end_time, double horizon, bool diverged,
                                   const std::string& reason, double penalty) const {
  Metrics out = m_;
  const int n = static_cast<int>(band_.size());
  out.settled.assign(n, true);
  for (int i = 0; i < n; ++i) {
    if (outside_now_[i] || diverged) {
      out.settled[i] = false;
      out.settling_time(i) = end_time;
    } else {
      out.settling_time(i) = last_outside_(i) < 0.0 ? 0.0 : last_outside_(i) + h_;
    }
  }
  out.diverged = diverged;
  out.divergence_reason = reason;
  out.divergence_time = diverged ? end_time : 0.0;
  out.cost = diverged ? penalty * (2.0 - std::clamp(end_time / horizon, 0.0, 1.0)) : out.itae;
  return out;
}

}  // namespace fopid
