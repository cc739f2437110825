// Verification of generated dynamics against KDL, the templated algorithms and the defining
// properties of M and C (see rdyn/verify.hpp).
#include "rdyn/verify.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "quiet_console.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/model.hpp"

namespace rdyn::verify {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

bool is_kdl_movable(const KDL::Joint& joint) {
  return joint.getType() != KDL::Joint::None;
}

// Copies the segments below `parent` of `from` into `to` (depth-first, iteratively: URDFs may
// be deep).
void copy_subtree(const KDL::Tree& from, const std::string& parent, KDL::Tree& to) {
  std::vector<std::string> stack{parent};
  while (!stack.empty()) {
    const std::string name = stack.back();
    stack.pop_back();
    const auto element = from.getSegment(name);
    for (const auto& child : GetTreeElementChildren(element->second)) {
      if (!to.addSegment(GetTreeElementSegment(child->second), name)) {
        throw std::runtime_error("KDL: cannot add segment " + child->first);
      }
      stack.push_back(child->first);
    }
  }
}

// Portable uniform numbers: splitmix64, 53-bit mantissa (std:: distributions differ between
// standard libraries, this does not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    const double u = static_cast<double>(z >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t state_;
};

// Worst entry-wise error of one quantity against one reference, over the states.
struct Accumulator {
  double worst_abs = 0.0;
  int worst_state = -1;
  double scale = 0.0;  // largest |reference entry|
  void add(const MatrixXd& value, const MatrixXd& reference, int state) {
    const double e = (value - reference).cwiseAbs().maxCoeff();
    if (!(e <= worst_abs)) {  // NaN counts as worst
      worst_abs = std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
      worst_state = state;
    }
    scale = std::max(scale, reference.cwiseAbs().maxCoeff());
  }
  // worst_abs / max(scale, floor); `floor` is 1e-3 of the robot's scale for the kind of quantity
  // (rdyn/verify.hpp).
  double relative(double floor) const {
    const double s = std::max(scale, floor);
    if (worst_abs == 0.0) return 0.0;
    return s > 0.0 ? worst_abs / s : std::numeric_limits<double>::infinity();
  }
};

// Appended to the JIT translation unit: the generated mass_matrix on a dual number
// q + ε q̇, whose ε part is Ṁ = Σ_i ∂M/∂q_i q̇_i exactly (forward-mode differentiation of the
// very code under test). The operations are those the emitter prints (+, −, ×, ÷, negation,
// sin, cos, sqrt, exp, log, tanh).
constexpr const char* kDualExports = R"(
// urdf2dyn verify: Mdot of the generated mass_matrix along qd, by dual numbers.
namespace fopid_verify_dual {
struct D {
  double v = 0.0, d = 0.0;
  D() = default;
  D(double value) : v(value) {}
  D(double value, double derivative) : v(value), d(derivative) {}
};
inline D operator+(const D& a, const D& b) { return {a.v + b.v, a.d + b.d}; }
inline D operator-(const D& a, const D& b) { return {a.v - b.v, a.d - b.d}; }
inline D operator*(const D& a, const D& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline D operator/(const D& a, const D& b) {
  return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)};
}
inline D operator-(const D& a) { return {-a.v, -a.d}; }
inline D operator+(const D& a) { return a; }
inline D sin(const D& a) { return {std::sin(a.v), std::cos(a.v) * a.d}; }
inline D cos(const D& a) { return {std::cos(a.v), -std::sin(a.v) * a.d}; }
inline D sqrt(const D& a) { const double s = std::sqrt(a.v); return {s, a.d / (2.0 * s)}; }
inline D exp(const D& a) { const double e = std::exp(a.v); return {e, e * a.d}; }
inline D log(const D& a) { return {std::log(a.v), a.d / a.v}; }
inline D tanh(const D& a) { const double t = std::tanh(a.v); return {t, (1.0 - t * t) * a.d}; }
}  // namespace fopid_verify_dual
FOPID_JIT_EXPORT void fopid_verify_mass_matrix_derivative(const double* q, const double* qd,
                                                          double* M, double* Mdot) {
  using fopid_verify_dual::D;
  D x[m::kDof];
  D out[m::kDof * m::kDof];
  for (int i = 0; i < m::kDof; ++i) x[i] = D(q[i], qd[i]);
  m::mass_matrix(x, out);
  for (int i = 0; i < m::kDof * m::kDof; ++i) {
    M[i] = out[i].v;
    Mdot[i] = out[i].d;
  }
}
// The gravity the header was generated for (m/s², root frame), to say so when it is not the
// one checked against.
FOPID_JIT_EXPORT const double* fopid_verify_gravity() { return m::kGravity; }
)";
// Denominators of the relative errors are at least this fraction of the robot's scale for the
// kind of quantity (see rdyn/verify.hpp).
constexpr double kScaleFloor = 1e-3;

constexpr const char* kMassDerivativeSymbol = "fopid_verify_mass_matrix_derivative";
constexpr const char* kGravityVectorSymbol = "fopid_verify_gravity";
using VectorFn = const double* (*)();
using MassDerivativeFn = void (*)(const double* q, const double* qd, double* M, double* Mdot);

// The namespace of a header urdf2dyn wrote: its first line `namespace NAME {`.
std::string header_namespace(const std::string& text, const std::string& file) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("namespace ", 0) == 0 && line.size() > 12 &&
        line.compare(line.size() - 2, 2, " {") == 0) {
      const std::string name = line.substr(10, line.size() - 12);
      if (is_valid_identifier(name)) return name;
    }
  }
  throw ModelError(file +
                   ": --header: no line 'namespace NAME {'; not a header written by urdf2dyn");
}

MatrixXd row_major(const double* data, int rows, int cols) {
  MatrixXd out(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) out(i, j) = data[i * cols + j];
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// KDL reference

struct KdlReference::Impl {
  KDL::Tree tree;
  int n = 0;
  std::vector<int> dof_index;  // chain joint i -> the tree's q number
  std::vector<std::pair<std::string, double>> held;
  KDL::JntArray held_q;  // tree-sized: the held joints' values, 0 at the degrees of freedom
  std::unique_ptr<KDL::TreeIdSolver_RNE> with_gravity, without_gravity;

  VectorXd id(KDL::TreeIdSolver_RNE& solver, const VectorXd& q, const VectorXd& qd,
              const VectorXd& qdd) const {
    if (q.size() != n || qd.size() != n || qdd.size() != n) {
      throw std::invalid_argument("KdlReference: q, qd and qdd must have " + std::to_string(n) +
                                  " entries");
    }
    const unsigned nj = tree.getNrOfJoints();
    KDL::JntArray tq = held_q, tqd(nj), tqdd(nj), tau(nj);
    for (int i = 0; i < n; ++i) {
      tq(dof_index[i]) = q(i);
      tqd(dof_index[i]) = qd(i);
      tqdd(dof_index[i]) = qdd(i);
    }
    if (solver.CartToJnt(tq, tqd, tqdd, KDL::WrenchMap(), tau) < 0) {
      throw std::runtime_error("KDL tree inverse dynamics failed");
    }
    VectorXd out(n);
    for (int i = 0; i < n; ++i) out(i) = tau(dof_index[i]);
    return out;
  }
};

KdlReference::KdlReference(const std::filesystem::path& urdf, const Chain& chain,
                           const ChainOptions& options, const Eigen::Vector3d& gravity)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.n = chain.dof();
  const std::string source = urdf.string();
  urdf::ModelInterfaceSharedPtr model;
  {
    // urdfdom's own warnings were already collected by load_chain (Chain::warnings); this
    // second parse stays quiet so that they are printed once.
    const rdyn::detail::QuietConsole quiet;
    model = urdf::parseURDF(read_file(urdf));
  }
  if (model == nullptr || model->getRoot() == nullptr) {
    throw std::runtime_error(source + ": urdfdom cannot parse it for the KDL reference");
  }
  // The model the front end documents (rdyn/urdf_chain.hpp): a massless link has no
  // rotational inertia (its tensor is a placeholder); the fixed root's inertia never matters
  // (and kdl_parser would print a warning about it).
  for (auto& [name, link] : model->links_) {
    if (link->inertial != nullptr && link->inertial->mass == 0.0) {
      link->inertial->ixx = link->inertial->ixy = link->inertial->ixz = 0.0;
      link->inertial->iyy = link->inertial->iyz = link->inertial->izz = 0.0;
    }
  }
  std::const_pointer_cast<urdf::Link>(model->getRoot())->inertial.reset();
  KDL::Tree full;
  if (!kdl_parser::treeFromUrdfModel(*model, full)) {
    throw std::runtime_error(source + ": kdl_parser cannot build a KDL tree");
  }
  if (full.getSegment(chain.root_link) == full.getSegments().end()) {
    throw std::runtime_error(source + ": root link '" + chain.root_link + "' not in the KDL tree");
  }
  // Rooted at the chain's root: the gravity of the generated code is in that frame, and
  // nothing above it moves.
  if (chain.root_link == full.getRootSegment()->first) {
    d.tree = full;
  } else {
    d.tree = KDL::Tree(chain.root_link);
    copy_subtree(full, chain.root_link, d.tree);
  }

  // Tree joint numbers by name.
  std::map<std::string, int> index;
  for (const auto& [name, element] : d.tree.getSegments()) {
    const KDL::Joint& joint = GetTreeElementSegment(element).getJoint();
    if (is_kdl_movable(joint))
      index[joint.getName()] = static_cast<int>(GetTreeElementQNr(element));
  }
  std::set<std::string> dofs;
  for (const Joint& joint : chain.joints) {
    const auto it = index.find(joint.name);
    if (it == index.end()) {
      throw std::runtime_error(source + ": joint '" + joint.name + "' is not in the KDL tree");
    }
    d.dof_index.push_back(it->second);
    dofs.insert(joint.name);
  }

  // Lock values, by the rules of urdf_chain.hpp: --lock; a mimic joint follows its mimicked
  // joint unless that is a degree of freedom (then, off the chain, 0); anything else 0.
  const std::size_t max_depth = model->joints_.size() + 1;
  std::function<std::optional<double>(const std::string&, std::size_t)> lock_value =
      [&](const std::string& name, std::size_t depth) -> std::optional<double> {
    if (depth > max_depth) return std::nullopt;
    if (const auto it = options.locks.find(name); it != options.locks.end()) return it->second;
    const urdf::JointConstSharedPtr joint = model->getJoint(name);
    if (joint == nullptr) return std::nullopt;
    if (joint->mimic != nullptr) {
      const std::optional<double> base = lock_value(joint->mimic->joint_name, depth + 1);
      if (!base) return std::nullopt;
      return joint->mimic->multiplier * *base + joint->mimic->offset;
    }
    if (dofs.count(name) != 0) return std::nullopt;
    return 0.0;
  };
  d.held_q = KDL::JntArray(d.tree.getNrOfJoints());
  for (const auto& [name, q_nr] : index) {
    if (dofs.count(name) != 0) continue;
    const double value = lock_value(name, 0).value_or(0.0);
    d.held.emplace_back(name, value);
    d.held_q(q_nr) = value;
  }
  d.with_gravity = std::make_unique<KDL::TreeIdSolver_RNE>(
      d.tree, KDL::Vector(gravity.x(), gravity.y(), gravity.z()));
  d.without_gravity = std::make_unique<KDL::TreeIdSolver_RNE>(d.tree, KDL::Vector::Zero());
}

KdlReference::~KdlReference() = default;

MatrixXd KdlReference::mass(const VectorXd& q) const {
  const int n = impl_->n;
  MatrixXd m(n, n);
  const VectorXd zero = VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    m.col(i) = impl_->id(*impl_->without_gravity, q, zero, VectorXd::Unit(n, i));
  }
  return m;
}

VectorXd KdlReference::coriolis_times_velocity(const VectorXd& q, const VectorXd& qd) const {
  const VectorXd zero = VectorXd::Zero(impl_->n);
  return impl_->id(*impl_->without_gravity, q, qd, zero);
}

VectorXd KdlReference::gravity(const VectorXd& q) const {
  const VectorXd zero = VectorXd::Zero(impl_->n);
  return impl_->id(*impl_->with_gravity, q, zero, zero);
}

VectorXd KdlReference::inverse_dynamics(const VectorXd& q, const VectorXd& qd,
                                        const VectorXd& qdd) const {
  return impl_->id(*impl_->with_gravity, q, qd, qdd);
}

const std::vector<std::pair<std::string, double>>& KdlReference::held_joints() const {
  return impl_->held;
}

// ---------------------------------------------------------------------------------------------
// States

void random_state(const Chain& chain, std::uint64_t seed, int index, VectorXd& q, VectorXd& qd,
                  VectorXd& qdd) {
  const int n = chain.dof();
  q.resize(n);
  qd.resize(n);
  qdd.resize(n);
  // One stream per state, so that state k is the same whatever --states says.
  Random random(seed * 0x100000001B3ULL + static_cast<std::uint64_t>(index));
  for (int i = 0; i < n; ++i) {
    const JointLimits& lim = chain.joints[i].limits;
    const double lo = lim.has_position_limits ? lim.lower : -M_PI;
    const double hi = lim.has_position_limits ? lim.upper : M_PI;
    const double v = lim.velocity > 0.0 ? lim.velocity : 2.0;
    q(i) = random.uniform(lo, hi);
    qd(i) = random.uniform(-v, v);
    qdd(i) = random.uniform(-5.0, 5.0);
  }
}

// ---------------------------------------------------------------------------------------------
// The run

bool Report::passed() const {
  if (!mismatch.empty() || checks.empty()) return false;
  return std::all_of(checks.begin(), checks.end(), [](const Check& c) { return c.passed; });
}

std::vector<std::string> Report::failed_quantities() const {
  std::vector<std::string> out;
  for (const Check& c : checks) {
    if (!c.passed) out.push_back(c.quantity + " vs " + c.reference);
  }
  return out;
}

Report run(const std::filesystem::path& urdf, const Options& options) {
  if (options.states < 1) throw ModelError("--states must be at least 1");
  const Chain chain = load_chain(urdf, options.chain);
  const int n = chain.dof();
  Report report;
  report.urdf = urdf.string();
  report.dof = n;
  report.states = options.states;
  report.seed = options.seed;
  report.tolerance = options.tolerance;
  report.notes = chain.notes;
  report.warnings = chain.warnings;

  // The code under test.
  std::string header;
  std::string name = jit::kNamespace;
  if (options.header_file.empty()) {
    if (options.gravity == Eigen::Vector3d(0.0, 0.0, -9.81)) {
      header = jit::generate_jit_header(chain, sha256_hex(read_file(urdf)));
    } else {  // as urdf2dyn --gravity would write it
      GeneratorOptions generator;
      generator.name = jit::kNamespace;
      generator.gravity = options.gravity;
      generator.source_file_name = "(fopid jit)";
      generator.source_sha256 = sha256_hex(read_file(urdf));
      header = generate_header(chain, generator).text;
    }
    report.header_source = "generated in-process";
  } else {
    const std::string file = options.header_file.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options.header_file, ec)) {
      std::error_code other;
      throw ModelError(file + ": --header: " +
                       (std::filesystem::is_directory(options.header_file, other)
                            ? "is a directory, not a header"
                        : std::filesystem::exists(options.header_file, other)
                            ? "is not a regular file"
                            : "no such file"));
    }
    try {
      header = read_file(options.header_file);
    } catch (const std::exception& e) {
      throw ModelError(file + ": --header: " + e.what());
    }
    name = header_namespace(header, file);
    report.header_source = file;
  }
  report.header_sha256 = sha256_hex(header);
  const jit::Library lib = jit::load_translation_unit(
      jit::translation_unit(header, name) + kDualExports, report.header_sha256, n, options.jit);
  const auto mass_derivative =
      reinterpret_cast<MassDerivativeFn>(lib.symbol(kMassDerivativeSymbol));
  if (mass_derivative == nullptr) {
    throw jit::Error(jit::Error::Kind::load_failed,
                     std::string("symbol ") + kMassDerivativeSymbol + " missing");
  }
  const int header_dof = reinterpret_cast<jit::IntFn>(lib.symbol(jit::kDofSymbol))();
  if (header_dof != n) {
    report.mismatch =
        "the header has " + std::to_string(header_dof) + " DoF, the chain " + std::to_string(n);
    return report;
  }
  const char* const* names = reinterpret_cast<jit::NamesFn>(lib.symbol(jit::kJointNamesSymbol))();
  for (int i = 0; i < n; ++i) {
    if (chain.joints[i].name != names[i]) {
      report.mismatch = "joint " + std::to_string(i + 1) + " of the header is '" + names[i] +
                        "', of the chain '" + chain.joints[i].name + "'";
      return report;
    }
  }
  const auto header_gravity = reinterpret_cast<VectorFn>(lib.symbol(kGravityVectorSymbol));
  if (header_gravity == nullptr) {
    throw jit::Error(jit::Error::Kind::load_failed,
                     std::string("symbol ") + kGravityVectorSymbol + " missing");
  }
  const Eigen::Vector3d generated_for(header_gravity()[0], header_gravity()[1],
                                      header_gravity()[2]);
  if (generated_for != options.gravity) {
    // Shortest text that reads back to the same doubles, so the --gravity given works.
    const auto text = [](const Eigen::Vector3d& g) {
      std::string out;
      for (int k = 0; k < 3; ++k) {
        char buffer[32];
        const auto end = std::to_chars(buffer, buffer + sizeof buffer, g(k)).ptr;
        out.append(k > 0 ? "," : "").append(buffer, end);
      }
      return out;
    };
    report.mismatch = "the header was generated for gravity " + text(generated_for) +
                      " m/s^2, the check is for " + text(options.gravity) +
                      " (give verify --gravity " + text(generated_for) + ")";
    return report;
  }
  const auto mass_and_bias = reinterpret_cast<jit::MassAndBiasFn>(lib.symbol(jit::kMassAndBias));
  const auto inverse_dynamics =
      reinterpret_cast<jit::InverseDynamicsFn>(lib.symbol(jit::kInverseDynamics));
  const auto gravity = reinterpret_cast<jit::GravityFn>(lib.symbol(jit::kGravity));
  const auto coriolis = reinterpret_cast<jit::CoriolisFn>(lib.symbol(jit::kCoriolisMatrix));

  const KdlReference kdl(urdf, chain, options.chain, options.gravity);
  const Model<double> model = make_model(chain, options.gravity);

  enum Row { kM, kC, kCqd, kG, kBias, kTau, kRows };
  Accumulator vs_kdl[kRows], vs_templated[kRows];
  Accumulator symmetry, skew;
  double skew_scale = 0.0;
  double worst_ratio = std::numeric_limits<double>::infinity();
  int worst_ratio_state = -1;
  double tau_scale = 0.0;  // largest |τ| of KDL, N·m
  double qd_scale = 0.0;   // largest |q̇|, rad/s

  std::vector<double> buf_m(n * n), buf_m2(n * n), buf_mdot(n * n), buf_c(n * n), buf_b(n),
      buf_g(n), buf_tau(n);
  VectorXd q, qd, qdd;
  for (int s = 0; s < options.states; ++s) {
    random_state(chain, options.seed, s, q, qd, qdd);
    mass_and_bias(q.data(), qd.data(), buf_m.data(), buf_b.data());
    coriolis(q.data(), qd.data(), buf_c.data());
    gravity(q.data(), buf_g.data());
    inverse_dynamics(q.data(), qd.data(), qdd.data(), buf_tau.data());
    mass_derivative(q.data(), qd.data(), buf_m2.data(), buf_mdot.data());
    const MatrixXd m = row_major(buf_m.data(), n, n);
    const MatrixXd mdot = row_major(buf_mdot.data(), n, n);
    const MatrixXd c = row_major(buf_c.data(), n, n);
    const VectorXd b = Eigen::Map<const VectorXd>(buf_b.data(), n);
    const VectorXd g = Eigen::Map<const VectorXd>(buf_g.data(), n);
    const VectorXd tau = Eigen::Map<const VectorXd>(buf_tau.data(), n);
    const VectorXd cqd = c * qd;

    const VectorXd kdl_g = kdl.gravity(q);
    const VectorXd kdl_cqd = kdl.coriolis_times_velocity(q, qd);
    const VectorXd kdl_tau = kdl.inverse_dynamics(q, qd, qdd);
    vs_kdl[kM].add(m, kdl.mass(q), s);
    vs_kdl[kCqd].add(cqd, kdl_cqd, s);
    vs_kdl[kG].add(g, kdl_g, s);
    vs_kdl[kBias].add(b, kdl_cqd + kdl_g, s);
    vs_kdl[kTau].add(tau, kdl_tau, s);
    tau_scale = std::max(tau_scale, kdl_tau.cwiseAbs().maxCoeff());
    qd_scale = std::max(qd_scale, qd.cwiseAbs().maxCoeff());

    const MatrixXd t_c = coriolis_matrix(model, q, qd);
    vs_templated[kM].add(m, crba(model, q), s);
    vs_templated[kC].add(c, t_c, s);
    vs_templated[kCqd].add(cqd, t_c * qd, s);
    vs_templated[kG].add(g, gravity_torque(model, q), s);
    vs_templated[kBias].add(b, bias_torque(model, q, qd), s);
    vs_templated[kTau].add(tau, rnea(model, q, qd, qdd), s);

    symmetry.add(m, m.transpose(), s);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (m + m.transpose()),
                                                      Eigen::EigenvaluesOnly);
    const double ratio = eig.info() == Eigen::Success
                             ? eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff()
                             : -std::numeric_limits<double>::infinity();
    if (!(ratio >= worst_ratio)) {
      worst_ratio = ratio;
      worst_ratio_state = s;
    }
    const MatrixXd skew_matrix = mdot - 2.0 * c;
    skew.add(skew_matrix + skew_matrix.transpose(), MatrixXd::Zero(n, n), s);
    skew_scale = std::max({skew_scale, mdot.cwiseAbs().maxCoeff(), 2.0 * c.cwiseAbs().maxCoeff()});
  }

  const double tol = options.tolerance;
  auto add = [&](const std::string& quantity, const std::string& reference, double value, int state,
                 bool passed, const std::string& note = {}) {
    report.checks.push_back({quantity, reference, value, state, passed, note});
  };
  auto add_error = [&](const std::string& quantity, const std::string& reference,
                       const Accumulator& a, double fallback) {
    const double e = a.relative(fallback);
    add(quantity, reference, e, a.worst_state, e <= tol);
  };
  const char* kKdl = "KDL tree RNEA";
  const char* kTemplated = "templated";
  const char* kProperty = "property";
  const std::string names_of[kRows] = {"M(q)", "C(q,qd)",         "C(q,qd)*qd",
                                       "G(q)", "C(q,qd)*qd+G(q)", "inverse dynamics"};
  // Floors of the denominators: 1e-3 of the torques for torques, of max|M|·max|q̇| for C
  // (its natural scale), none for M (positive definite, never ~0).
  const double torque_floor = kScaleFloor * tau_scale;
  const double c_floor = kScaleFloor * vs_kdl[kM].scale * qd_scale;
  for (int r = 0; r < kRows; ++r) {
    const double floor = r == kM ? 0.0 : r == kC ? c_floor : torque_floor;
    if (r != kC) add_error(names_of[r], kKdl, vs_kdl[r], floor);
    add_error(names_of[r], kTemplated, vs_templated[r], floor);
  }
  const double sym = symmetry.relative(0.0);
  add("M(q) symmetric", kProperty, sym, symmetry.worst_state, sym <= tol, "max|M - M^T| / max|M|");
  add("M(q) positive definite", kProperty, worst_ratio, worst_ratio_state, worst_ratio > 0.0,
      "min eigenvalue / max eigenvalue (> 0)");
  const double sk =
      skew.worst_abs == 0.0 ? 0.0 : skew.worst_abs / std::max(skew_scale, 2.0 * c_floor);
  add("Mdot - 2C skew", kProperty, sk, skew.worst_state, sk <= tol,
      "max|N + N^T| / max(|Mdot|, |2C|), N = Mdot - 2C, Mdot exact (dual numbers)");
  return report;
}

std::string format_table(const Report& report) {
  std::ostringstream out;
  out << "urdf2dyn verify: " << report.urdf << ": " << report.dof << " DoF, " << report.states
      << " random states (seed " << report.seed << "), header " << report.header_source
      << " (SHA-256 " << report.header_sha256 << ")\n";
  if (!report.mismatch.empty()) {
    out << "FAIL: the header does not fit this check: " << report.mismatch << "\n";
    return out.str();
  }
  out << std::left << std::setw(24) << "quantity" << std::setw(15) << "reference" << std::setw(18)
      << "worst" << std::setw(7) << "state"
      << "result\n";
  for (const Check& c : report.checks) {
    char value[32];
    std::snprintf(value, sizeof value, "%.2e", c.value);
    out << std::left << std::setw(24) << c.quantity << std::setw(15) << c.reference << std::setw(18)
        << value << std::setw(7)
        << (c.worst_state < 0 ? std::string("-") : std::to_string(c.worst_state))
        << (c.passed ? "ok" : "FAIL");
    if (!c.note.empty()) out << "  (" << c.note << ")";
    out << "\n";
  }
  out << "relative error: max over the states of max|generated - reference|, divided by max over "
         "the states of max|reference| (at least 1e-3 of the torques, or of max|M| max|qd| for "
         "C)\n";
  char tol[32];
  std::snprintf(tol, sizeof tol, "%.0e", report.tolerance);
  if (report.passed()) {
    out << "PASS: every relative error <= " << tol << "\n";
  } else {
    out << "FAIL:";
    const std::vector<std::string> failed = report.failed_quantities();
    for (std::size_t i = 0; i < failed.size(); ++i) out << (i == 0 ? " " : ", ") << failed[i];
    out << " (tolerance " << tol << ")\n";
  }
  return out.str();
}

}  // namespace rdyn::verify
