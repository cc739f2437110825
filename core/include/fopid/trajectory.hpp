// The reference trajectory q_d(t), q̇_d(t), q̈_d(t) the controller tracks (Rezali et al. 2023,
// section 4, eq. (24)).
//
// What it is for
//   A rest-to-rest quintic from q_start to q_end over a duration T,
//     q_d(t) = q_start + (q_end − q_start) p(t/T),  p(s) = 10 s³ − 15 s⁴ + 6 s⁵,     (24)
//   (zero velocity and acceleration at both ends), or a multi-point path: a start point and a
//   sequence of waypoints, each reached by its own quintic segment of the given duration. After
//   the last segment the reference holds the last point (q̇_d = q̈_d = 0).
//
// Usage
//   const fopid::Reference ref = fopid::Reference::quintic(q_init, q_fin, 10.0);
//   fopid::ReferenceSample s;  ref.evaluate(t, s);   // s.position, s.velocity, s.acceleration
//
// Values are immutable and thread-safe; evaluate() does not allocate. Units: rad (m), s.
#pragma once

#include <vector>

#include "fopid/dynamics.hpp"

namespace fopid {

struct ReferenceSample {
  JointVector position;      // q_d, rad
  JointVector velocity;      // q̇_d, rad/s
  JointVector acceleration;  // q̈_d, rad/s²
};

struct Waypoint {
  JointVector position;   // rad
  double duration = 1.0;  // s, time of the quintic segment that reaches it (>= kMinSegment)
};

// Shortest segment accepted, s. Below it the quintic's q̈ ∝ 1/T² is not finite at all (T² under
// the smallest double), or the segment's end is not a distinct time after its start.
inline constexpr double kMinSegment = 1e-9;

class Reference {
 public:
  // Eq. (24). Throws std::invalid_argument if T <= 0 or the sizes differ.
  static Reference quintic(const JointVector& q_start, const JointVector& q_end, double duration);
  // Rest-to-rest quintic segments start -> waypoints[0] -> waypoints[1] -> ...
  static Reference path(const JointVector& q_start, const std::vector<Waypoint>& waypoints);

  void evaluate(double t, ReferenceSample& out) const;

  int dof() const { return static_cast<int>(start_.size()); }
  double duration() const { return segment_end_.empty() ? 0.0 : segment_end_.back(); }
  const JointVector& start() const { return start_; }
  const JointVector& end() const { return points_.back(); }
  // Per joint max − min of the points visited (the travel used for the settling band).
  JointVector travel() const;

 private:
  JointVector start_;
  std::vector<JointVector> points_;  // segment end points
  std::vector<double> segment_end_;  // cumulative end times, s
};

}  // namespace fopid
