// Quintic rest-to-rest segments (eq. (24)) and multi-point paths.
#include "fopid/trajectory.hpp"

#include <cmath>
#include <stdexcept>

namespace fopid {

Reference Reference::quintic(const JointVector& q_start, const JointVector& q_end,
                             double duration) {
  return path(q_start, {Waypoint{q_end, duration}});
}

Reference Reference::path(const JointVector& q_start, const std::vector<Waypoint>& waypoints) {
  if (waypoints.empty()) throw std::invalid_argument("trajectory: no waypoint");
  Reference ref;
  ref.start_ = q_start;
  double t = 0.0;
  for (const Waypoint& w : waypoints) {
    if (!(w.duration > 0.0) || !std::isfinite(w.duration)) {
      throw std::invalid_argument("trajectory: segment duration must be finite and > 0");
    }
    if (w.position.size() != q_start.size()) {
      throw std::invalid_argument("trajectory: waypoint size differs from the start's");
    }
    // The segment as evaluate() sees it, end − start: at least kMinSegment, or its q̈ is NaN.
    if (!(w.duration >= kMinSegment) || !((t + w.duration) - t >= kMinSegment)) {
      throw std::invalid_argument("trajectory: segment duration must be at least 1e-9 s");
    }
    t += w.duration;
    ref.points_.push_back(w.position);
    ref.segment_end_.push_back(t);
  }
  return ref;
}

void Reference::evaluate(double t, ReferenceSample& out) const {
  const int n = dof();
  out.position.resize(n);
  out.velocity.setZero(n);
  out.acceleration.setZero(n);
  if (!(t < duration())) {  // after the last segment (or NaN): hold the last point
    out.position = points_.back();
    return;
  }
  std::size_t k = 0;
  while (t >= segment_end_[k]) ++k;
  const double t0 = k == 0 ? 0.0 : segment_end_[k - 1];
  const double T = segment_end_[k] - t0;
  const JointVector& a = k == 0 ? start_ : points_[k - 1];
  const JointVector& b = points_[k];
  const double s = t <= t0 ? 0.0 : (t - t0) / T;
  const double s2 = s * s, s3 = s2 * s;
  const double p = s3 * (10.0 - 15.0 * s + 6.0 * s2);      // eq. (24)
  const double dp = 30.0 * s2 * (1.0 - 2.0 * s + s2) / T;  // dp/dt
  const double ddp = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2) / (T * T);
  const JointVector delta = b - a;
  out.position = a + delta * p;
  out.velocity = delta * dp;
  out.acceleration = delta * ddp;
}

JointVector Reference::travel() const {
  JointVector lo = start_, hi = start_;
  for (const JointVector& p : points_) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

}  // namespace fopid
