// Refuses chains whose joint-space inertia matrix M(q) is singular, i.e. where some joint
// motion moves no mass (e.g. every link past a joint is massless, or a revolute joint turns a
// body about an axis through its COM that carries zero rotational inertia).
#pragma once

#include "rdyn/chain.hpp"

namespace rdyn {

// Evaluates M(q) at q = 0 and at a few fixed pseudo-random configurations within the limits,
// and factors it root to tip (Cholesky without pivoting). A pivot below
// kSingularPivotTolerance · max(1, largest diagonal entry) throws ModelError naming the joint
// whose motion adds no inertia. Not a proof for all q, but catches structurally singular chains.
void check_mass_matrix_regular(const Chain& chain);

inline constexpr double kSingularPivotTolerance = 1e-12;

}  // namespace rdyn
