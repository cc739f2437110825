// Recursive Newton–Euler algorithm (Featherstone 2008, table 5.1): inverse dynamics
//   τ = M(q) q̈ + C(q, q̇) q̇ + G(q)
// of eq. (1) of the paper without friction (see friction.hpp), and its two special cases the
// simulator needs most: the bias C(q, q̇) q̇ + G(q) (q̈ = 0) and gravity G(q) (q̇ = q̈ = 0).
// Gravity enters as a fictitious acceleration −g of the root, so G costs no extra pass.
//
// Templated on the scalar; with the symbolic scalar, q̇ = q̈ = 0 given as exact constants makes
// `gravity_torque` produce only the gravity terms.
#pragma once

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

template <class S>
using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;

// τ = M q̈ + C q̇ + G, N·m (N for prismatic joints).
template <class S>
VectorX<S> rnea(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& qd,
                const VectorX<S>& qdd);

// C(q, q̇) q̇ + G(q).
template <class S>
VectorX<S> bias_torque(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& qd);

// G(q).
template <class S>
VectorX<S> gravity_torque(const Model<S>& model, const VectorX<S>& q);

}  // namespace rdyn

#include "rdyn/algorithm/rnea.hxx"
