// A user's controller on the installed fopid package: the two-link arm's generated dynamics
// (add_robot_dynamics in CMakeLists.txt), checked against the templated algorithms on the same
// URDF, then a CTC + FOPID simulation set up in code, without any file besides the URDF.
// Exit 0 when the two dynamics agree and the arm settles on the reference; 1 otherwise.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "fopid/dynamics.hpp"
#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"
#include "rdyn/urdf_chain.hpp"
#include "two_link/two_link.hpp"

namespace {

FOPID_DEFINE_GENERATED_ROBOT(TwoLink, ::two_link);

// Largest |generated − templated| of M(q) and C(q, q̇)q̇ + G(q) over a few states, relative to
// the largest entry.
double largest_difference(const fopid::RobotDynamics& a, const fopid::RobotDynamics& b) {
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) {
    fopid::JointVector q(a.dof()), qd(a.dof());
    for (int i = 0; i < a.dof(); ++i) {
      q(i) = std::sin(1.3 * k + i);
      qd(i) = std::cos(0.7 * k - i);
    }
    fopid::JointMatrix Ma, Mb;
    fopid::JointVector ba, bb;
    a.mass_and_bias(q, qd, Ma, ba);
    b.mass_and_bias(q, qd, Mb, bb);
    const double scale = std::max(Ma.cwiseAbs().maxCoeff(), bb.cwiseAbs().maxCoeff());
    worst = std::max(worst, (Ma - Mb).cwiseAbs().maxCoeff() / scale);
    worst = std::max(worst, (ba - bb).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace

int main() try {
  const auto generated = std::make_shared<fopid::GeneratedDynamics<TwoLink>>("two_link");
  const auto templated = fopid::make_templated_dynamics(rdyn::load_chain(TWO_LINK_URDF));
  const double difference = largest_difference(*generated, *templated);
  std::printf("generated vs templated dynamics: largest relative difference %.3g\n", difference);

  // The scenario, field by field (what a YAML file would give).
  fopid::Scenario sc;
  sc.name = "two_link_example";
  sc.model = sc.plant = generated;
  const int n = sc.dof();
  fopid::JointVector q_start = fopid::JointVector::Zero(n), q_end(n);
  q_end << 0.8, -0.5;                                             // rad
  sc.reference = fopid::Reference::quintic(q_start, q_end, 2.0);  // eq. (24), 2 s
  sc.horizon = 3.0;                                               // s
  sc.initial_offset = fopid::JointVector::Zero(n);
  sc.initial_velocity = fopid::JointVector::Zero(n);
  sc.effort_limit = generated->info().effort_limit;  // N·m, from the URDF
  sc.armature = fopid::JointVector::Zero(n);
  sc.operators.control_period = sc.control_period;
  sc.operators.horizon = sc.horizon;
  sc.gains = fopid::Gains::uniform(n, /*kp=*/100, /*ki=*/20, /*kd=*/20, /*lambda=*/0.5,
                                   /*mu=*/0.9);
  fopid::validate(sc);

  const fopid::SimulationResult r = fopid::simulate(sc, sc.gains);
  bool settled = !r.metrics.diverged;
  for (bool s : r.metrics.settled) settled = settled && s;
  std::printf("ITAE %.6g rad·s², settled: %s, %ld control steps\n", r.metrics.itae,
              settled ? "yes" : "no", r.steps);
  return difference < 1e-12 && settled && std::isfinite(r.metrics.itae) ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
