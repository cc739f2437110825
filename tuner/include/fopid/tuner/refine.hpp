// Local refinement of the tuned gains with Ceres: bounded nonlinear least squares whose
// objective is the tuner's J = ITAE + P (fopid/tuner/problem.hpp) written as a sum of squares.
//
// Residuals (x = the problem's decision vector, h the control period, t_k = k h):
//   r_{k,i} = sqrt(w_k t_k (sqrt(e_{k,i}² + δ²) − δ)),  w_k = h (h/2 at both ends),
//     one per control sample and joint, so Σ r² is the trapezoidal ITAE of eq. (22) with |e|
//     smoothed within δ = RefineOptions::smoothing of zero;
//   r_i = sqrt(w · excess_i) per joint (kExcess) or one r = sqrt(P) (the other penalties);
//   a diverged run makes the evaluation fail (Ceres then shortens the step).
// Ceres minimises ½ Σ r², i.e. ½ J up to the smoothing. Bounds (the problem's) by projection:
// the residuals are evaluated at clamp(x) and the Jacobian is zero in coordinates outside the
// box, so Ceres solves an unconstrained problem. (With Ceres' own parameter bounds every trial
// step runs a projected line search that evaluates the Jacobian, 2–4 Jacobians = 22–44
// simulations per iteration instead of ~1.)
//
// Derivatives: central differences of the simulation, 1 + 2 n simulations per Jacobian
// (n = 5: 11), run in parallel (ParallelBfe's parallel_for). Steps h_j = relative_step ·
// max(|x_j|, 1 for gains, 0.1 for orders), shrunk to stay inside the bounds, one-sided on an
// active bound. The simulator is double-only, so automatic differentiation would need a Jet
// instantiation of the whole loop (docs/tuner.md).
//
// Refine() never returns a worse point than its start: J (the exact fitness) is evaluated at
// the start and at Ceres' solution and the better one is kept.
//
// Usage
//   fopid::tuner::RefineSummary s;
//   fopid::tuner::Refine({}, udp, global.best_x, &s);
//   s.x, s.cost_start, s.cost, s.brief_report
#pragma once

#include <string>

#include <pagmo/types.hpp>

#include "fopid/tuner/problem.hpp"

namespace fopid::tuner {

struct RefineOptions {
  int max_iterations = 15;      // Ceres iterations (each: one Jacobian + trial steps)
  double relative_step = 1e-4;  // finite-difference step, relative (see above)
  double smoothing = 1e-6;      // δ of |e| ≈ sqrt(e² + δ²) − δ, rad
  double function_tolerance = 1e-8;
  int threads = 0;       // simulations of one Jacobian in parallel; 0 = all cores
  bool verbose = false;  // Ceres' per-iteration log to stdout
};

struct RefineSummary {
  pagmo::vector_double x_start, x;      // start and result (x == x_start if Ceres did not improve)
  double cost_start = 0.0, cost = 0.0;  // J (exact fitness) at both
  double itae_start = 0.0, itae = 0.0;
  bool improved = false;  // cost < cost_start
  int simulations = 0;    // closed-loop runs made by the refinement
  double wall_seconds = 0.0;
  std::string brief_report;  // ceres::Solver::Summary::BriefReport()
};

void Refine(const RefineOptions& options, const TuningProblem& problem,
            const pagmo::vector_double& x0, RefineSummary* summary);

}  // namespace fopid::tuner
