#include "rdyn/mass_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "rdyn/algorithm/crba.hpp"
#include "rdyn/urdf_chain.hpp"

namespace rdyn {
namespace {

// Deterministic configurations: q = 0 and a few points spread over each joint's range.
Eigen::VectorXd probe_configuration(const Chain& chain, int probe) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(chain.dof());
  if (probe == 0) return q;
  std::uint64_t state = 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(probe);
  for (int i = 0; i < chain.dof(); ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;  // LCG (Knuth MMIX)
    const double u = static_cast<double>(state >> 11) * 0x1.0p-53;    // [0, 1)
    // Within the limits, clamped to ±π (rad; or ±π m) so that huge limits cannot overflow.
    const JointLimits& lim = chain.joints[i].limits;
    const bool bounded = lim.has_position_limits && lim.upper > lim.lower;
    const double lower = bounded ? std::max(lim.lower, -M_PI) : -M_PI;
    const double upper = bounded ? std::min(lim.upper, M_PI) : M_PI;
    q(i) = upper > lower ? (1.0 - u) * lower + u * upper : 0.5 * (lower + upper);
  }
  return q;
}

}  // namespace

void check_mass_matrix_regular(const Chain& chain) {
  const Model<double> model = make_model(chain);
  constexpr int kProbes = 4;
  for (int probe = 0; probe < kProbes; ++probe) {
    Eigen::MatrixXd m = crba(model, probe_configuration(chain, probe));
    if (!m.allFinite()) {
      throw ModelError(chain.source +
                       ": robot: the mass matrix overflows (inertial parameters or distances "
                       "too large for double precision)");
    }
    const double scale = std::max(1.0, m.diagonal().cwiseAbs().maxCoeff());
    // Cholesky root to tip, in place; the first vanishing pivot names the joint.
    for (int k = 0; k < m.rows(); ++k) {
      double pivot = m(k, k);
      for (int j = 0; j < k; ++j) pivot -= m(k, j) * m(k, j);
      if (!(pivot > kSingularPivotTolerance * scale)) {
        throw ModelError(chain.source + ": joint '" + chain.joints[k].name +
                         "': the mass matrix is singular: moving this joint moves no inertia "
                         "(massless links beyond it, or point masses or thin bodies on its axis)");
      }
      m(k, k) = std::sqrt(pivot);
      for (int i = k + 1; i < m.rows(); ++i) {
        double v = m(i, k);
        for (int j = 0; j < k; ++j) v -= m(i, j) * m(k, j);
        m(i, k) = v / m(k, k);
      }
    }
  }
}

}  // namespace rdyn
