// RobotDynamics: shared friction, the templated implementation and plant mismatch.
#include "fopid/dynamics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/model.hpp"
#include "rdyn/urdf_chain.hpp"  // rdyn::ModelError

namespace fopid {

void RobotDynamics::friction(const JointVector& qd, double velocity_scale, JointVector& f) const {
  const DynamicsInfo& m = info();
  const int n = dof();
  f.resize(n);
  for (int i = 0; i < n; ++i) {
    const double sign = velocity_scale > 0.0 ? std::tanh(qd(i) / velocity_scale)
                                             : (qd(i) > 0.0 ? 1.0 : (qd(i) < 0.0 ? -1.0 : 0.0));
    f(i) = m.damping(i) * qd(i) + m.coulomb(i) * sign;
  }
}

void RobotDynamics::mass_and_bias_batch(SimdArch arch, const double* q, const double* qd, double* M,
                                        double* b) const {
  const int w = simd_lanes(arch);
  const int n = dof();
  JointVector ql(n), qdl(n), bl;
  JointMatrix Ml;
  for (int l = 0; l < w; ++l) {
    for (int i = 0; i < n; ++i) {
      ql(i) = q[i * w + l];
      qdl(i) = qd[i * w + l];
    }
    mass_and_bias(ql, qdl, Ml, bl);
    for (int i = 0; i < n; ++i) {
      b[i * w + l] = bl(i);
      for (int j = 0; j < n; ++j) M[(i * n + j) * w + l] = Ml(i, j);
    }
  }
}

bool RobotDynamics::has_batch_kernel(SimdArch) const {
  return false;
}

void RobotDynamics::gravity(const JointVector& q, JointVector& g) const {
  JointMatrix M;
  mass_and_bias(q, JointVector::Zero(dof()), M, g);
}

void RobotDynamics::coriolis_matrix(const JointVector&, const JointVector&, JointMatrix&) const {
  throw std::logic_error(info().source + ": this dynamics implementation has no Coriolis matrix");
}

namespace {

// The templated double algorithms of codegen (dynamic-size Eigen inside; the slow path).
class TemplatedDynamics final : public RobotDynamics {
 public:
  explicit TemplatedDynamics(const rdyn::Chain& chain) : model_(rdyn::make_model(chain)) {
    const int n = chain.dof();
    info_.source = chain.source;
    info_.implementation = "templated";
    info_.code_source = "templated";
    for (JointVector* v : {&info_.position_lower, &info_.position_upper, &info_.velocity_limit,
                           &info_.effort_limit, &info_.damping, &info_.coulomb}) {
      v->resize(n);
    }
    const double inf = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const rdyn::Joint& j = chain.joints[i];
      info_.joint_names.push_back(j.name);
      info_.position_lower(i) = j.limits.has_position_limits ? j.limits.lower : -inf;
      info_.position_upper(i) = j.limits.has_position_limits ? j.limits.upper : inf;
      info_.velocity_limit(i) = j.limits.velocity;
      info_.effort_limit(i) = j.limits.effort;
      info_.damping(i) = j.damping;
      info_.coulomb(i) = j.friction;
    }
  }

  const DynamicsInfo& info() const override { return info_; }

  void mass_and_bias(const JointVector& q, const JointVector& qd, JointMatrix& M,
                     JointVector& b) const override {
    const rdyn::VectorX<double> qx = q;
    const rdyn::VectorX<double> qdx = qd;
    M = rdyn::crba(model_, qx);
    b = rdyn::bias_torque(model_, qx, qdx);
  }

  void inverse_dynamics(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                        JointVector& tau) const override {
    tau = rdyn::rnea(model_, rdyn::VectorX<double>(q), rdyn::VectorX<double>(qd),
                     rdyn::VectorX<double>(qdd));
  }

  void gravity(const JointVector& q, JointVector& g) const override {
    g = rdyn::gravity_torque(model_, rdyn::VectorX<double>(q));
  }

  void coriolis_matrix(const JointVector& q, const JointVector& qd, JointMatrix& C) const override {
    C = rdyn::coriolis_matrix(model_, rdyn::VectorX<double>(q), rdyn::VectorX<double>(qd));
  }

 private:
  rdyn::Model<double> model_;
  DynamicsInfo info_;
};

// Generated functions behind a table of pointers (the JIT's shared object).
class FunctionTableDynamics final : public RobotDynamics {
 public:
  FunctionTableDynamics(const DynamicsFunctionTable& table, std::string source,
                        std::string code_source, std::string header_sha256,
                        std::shared_ptr<const void> keep_alive)
      : table_(table), keep_alive_(std::move(keep_alive)) {
    info_.source = std::move(source);
    info_.implementation = "generated";
    info_.code_source = std::move(code_source);
    info_.header_sha256 = std::move(header_sha256);
    const int n = table.dof;
    for (JointVector* v : {&info_.position_lower, &info_.position_upper, &info_.velocity_limit,
                           &info_.effort_limit, &info_.damping, &info_.coulomb}) {
      v->resize(n);
    }
    for (int i = 0; i < n; ++i) {
      info_.joint_names.emplace_back(table.joint_names[i]);
      info_.position_lower(i) = table.position_lower[i];
      info_.position_upper(i) = table.position_upper[i];
      info_.velocity_limit(i) = table.velocity_limit[i];
      info_.effort_limit(i) = table.effort_limit[i];
      info_.damping(i) = table.damping[i];
      info_.coulomb(i) = table.coulomb[i];
    }
  }

  const DynamicsInfo& info() const override { return info_; }

  void mass_and_bias(const JointVector& q, const JointVector& qd, JointMatrix& M,
                     JointVector& b) const override {
    M.resize(table_.dof, table_.dof);
    b.resize(table_.dof);
    table_.mass_matrix_and_bias(q.data(), qd.data(), M.data(), b.data());
  }

  void mass_and_bias_batch(SimdArch arch, const double* q, const double* qd, double* M,
                           double* b) const override {
    for (const BatchMassAndBias& k : table_.batch) {
      if (k.arch == arch && k.function != nullptr) return k.function(q, qd, M, b);
    }
    RobotDynamics::mass_and_bias_batch(arch, q, qd, M, b);
  }

  bool has_batch_kernel(SimdArch arch) const override {
    for (const BatchMassAndBias& k : table_.batch) {
      if (k.arch == arch && k.function != nullptr) return true;
    }
    return false;
  }

  void inverse_dynamics(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                        JointVector& tau) const override {
    tau.resize(table_.dof);
    table_.inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());
  }

  void gravity(const JointVector& q, JointVector& g) const override {
    g.resize(table_.dof);
    table_.gravity(q.data(), g.data());
  }

  void coriolis_matrix(const JointVector& q, const JointVector& qd, JointMatrix& C) const override {
    const int n = table_.dof;
    double row_major[kMaxDof * kMaxDof];
    table_.coriolis_matrix(q.data(), qd.data(), row_major);
    C.resize(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) C(i, j) = row_major[i * n + j];
    }
  }

 private:
  DynamicsFunctionTable table_;
  std::shared_ptr<const void> keep_alive_;
  DynamicsInfo info_;
};

Eigen::Matrix3d point_inertia(const Eigen::Vector3d& r, double mass) {
  return mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
}

}  // namespace

DynamicsPtr make_templated_dynamics(const rdyn::Chain& chain) {
  if (chain.dof() > kMaxDof) {
    throw rdyn::ModelError(chain.source + ": " + std::to_string(chain.dof()) +
                           " joints; the simulator handles at most " + std::to_string(kMaxDof) +
                           " (FOPID_MAX_DOF; configure the library with -DFOPID_MAX_DOF=N)");
  }
  return std::make_shared<TemplatedDynamics>(chain);
}

DynamicsPtr make_function_table_dynamics(const DynamicsFunctionTable& table, std::string source,
                                         std::string code_source, std::string header_sha256,
                                         std::shared_ptr<const void> keep_alive) {
  if (table.dof < 1 || table.dof > kMaxDof) {
    throw std::invalid_argument(source + ": " + std::to_string(table.dof) +
                                " joints; the simulator handles 1 to " + std::to_string(kMaxDof));
  }
  const bool complete = table.joint_names != nullptr && table.position_lower != nullptr &&
                        table.position_upper != nullptr && table.velocity_limit != nullptr &&
                        table.effort_limit != nullptr && table.damping != nullptr &&
                        table.coulomb != nullptr && table.mass_matrix_and_bias != nullptr &&
                        table.inverse_dynamics != nullptr && table.gravity != nullptr &&
                        table.coriolis_matrix != nullptr;
  if (!complete) throw std::invalid_argument(source + ": incomplete dynamics function table");
  return std::make_shared<FunctionTableDynamics>(table, std::move(source), std::move(code_source),
                                                 std::move(header_sha256), std::move(keep_alive));
}

bool PlantMismatch::any() const {
  if (payload_mass != 0.0) return true;
  for (double s : link_mass_scale) {
    if (s != 1.0) return true;
  }
  for (double s : friction_scale) {
    if (s != 1.0) return true;
  }
  return false;
}

rdyn::Chain apply_mismatch(const rdyn::Chain& chain, const PlantMismatch& mismatch) {
  if (!(mismatch.payload_mass >= 0.0) || !std::isfinite(mismatch.payload_mass)) {
    throw std::invalid_argument("payload mass must be finite and >= 0");
  }
  // Far beyond any robot, and short of where M(q) and the torques overflow to inf (a payload
  // of 1e308 kg was accepted and every run "diverged").
  if (mismatch.payload_mass > kMaxMismatchFactor) {
    throw std::invalid_argument("payload mass must be at most 1e6 kg");
  }
  if (!(mismatch.payload_com.array().abs() <= kMaxPayloadOffset).all()) {
    throw std::invalid_argument("payload_com must be within 1e3 m of the flange on each axis");
  }
  for (double s : mismatch.link_mass_scale) {
    if (s > kMaxMismatchFactor)
      throw std::invalid_argument("link_mass_scale factors must be at most 1e6");
  }
  if (!mismatch.link_mass_scale.empty() &&
      static_cast<int>(mismatch.link_mass_scale.size()) != chain.dof()) {
    throw std::invalid_argument("link_mass_scale needs one factor per body (" +
                                std::to_string(chain.dof()) + ")");
  }
  if (!mismatch.friction_scale.empty() &&
      static_cast<int>(mismatch.friction_scale.size()) != chain.dof()) {
    throw std::invalid_argument("friction_scale needs one factor per joint (" +
                                std::to_string(chain.dof()) + ")");
  }
  rdyn::Chain out = chain;
  for (std::size_t i = 0; i < mismatch.friction_scale.size(); ++i) {
    const double s = mismatch.friction_scale[i];
    if (!(s >= 0.0) || !std::isfinite(s)) {
      throw std::invalid_argument("friction_scale factors must be finite and >= 0");
    }
    out.joints[i].damping *= s;
    out.joints[i].friction *= s;
  }
  for (std::size_t i = 0; i < mismatch.link_mass_scale.size(); ++i) {
    const double s = mismatch.link_mass_scale[i];
    if (!(s > 0.0) || !std::isfinite(s)) {
      throw std::invalid_argument("link_mass_scale factors must be finite and > 0");
    }
    out.bodies[i].mass *= s;
    out.bodies[i].inertia_com *= s;
  }
  if (mismatch.payload_mass > 0.0 && !out.bodies.empty()) {
    rdyn::Inertia& body = out.bodies.back();
    const Eigen::Vector3d p =
        chain.tip_pose.rotation * mismatch.payload_com + chain.tip_pose.translation;
    const double m = body.mass + mismatch.payload_mass;
    const Eigen::Vector3d com = (body.mass * body.com + mismatch.payload_mass * p) / m;
    body.inertia_com = body.inertia_com + point_inertia(body.com - com, body.mass) +
                       point_inertia(p - com, mismatch.payload_mass);
    body.mass = m;
    body.com = com;
  }
  // Factors and payloads that overflow the changed bodies' inertia: refused here, in the
  // user's words, rather than by the code generator on a non-finite constant.
  for (std::size_t i = 0; i < out.bodies.size(); ++i) {
    const rdyn::Inertia& b = out.bodies[i];
    if (!std::isfinite(b.mass) || !b.com.allFinite() || !b.inertia_com.allFinite()) {
      throw std::invalid_argument("the changed inertia of body " + std::to_string(i + 1) +
                                  " is not finite (a factor or the payload is too large)");
    }
  }
  return out;
}

}  // namespace fopid
