// Composite-rigid-body algorithm (Featherstone 2008, table 6.2): the joint-space inertia matrix
// M(q) of eq. (1), symmetric positive definite, filled completely (both triangles).
#pragma once

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

template <class S>
using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

// M(q), kg·m² (kg for prismatic rows/columns).
template <class S>
MatrixX<S> crba(const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q);

}  // namespace rdyn

#include "rdyn/algorithm/crba.hxx"
