// FOPID law (eq. (11)) and computed torque (eq. (12)).
#include "fopid/controller.hpp"

#include "anti_windup_input.hpp"
#include "step_formulas.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

namespace fopid {

Gains Gains::uniform(int dof, double kp, double ki, double kd, double lambda, double mu) {
  Gains g;
  g.kp = JointVector::Constant(dof, kp);
  g.ki = JointVector::Constant(dof, ki);
  g.kd = JointVector::Constant(dof, kd);
  g.lambda = JointVector::Constant(dof, lambda);
  g.mu = JointVector::Constant(dof, mu);
  return g;
}

namespace {

// A value as the shortest text that reads back to it (std::to_string's six decimals would
// print 1.0000001 as "1.000000", which then seems to obey the rule it broke).
std::string shortest(double value) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, value);
  return ec == std::errc() ? std::string(text, end) : std::to_string(value);
}

}  // namespace

std::string gain_rule_violation(std::string_view name, double value) {
  if (name == "lambda") return value > 0.0 && value <= 1.0 ? "" : "must be in (0, 1]";
  if (name == "mu") return value > 0.0 && value < 2.0 ? "" : "must be in (0, 2)";
  return value >= 0.0 ? "" : "must be >= 0";
}

void validate(const Gains& gains, int dof) {
  const std::pair<const char*, const JointVector*> all[] = {{"kp", &gains.kp},
                                                            {"ki", &gains.ki},
                                                            {"kd", &gains.kd},
                                                            {"lambda", &gains.lambda},
                                                            {"mu", &gains.mu}};
  for (const auto& [name, v] : all) {
    if (v->size() != dof) {
      throw std::invalid_argument(std::string(name) + ": needs " + std::to_string(dof) +
                                  " values, got " + std::to_string(v->size()));
    }
    if (!v->allFinite()) throw std::invalid_argument(std::string(name) + ": not finite");
  }
  for (const auto& [name, v] : {all[3], all[4]}) {
    for (int i = 0; i < dof; ++i) {
      const std::string why = gain_rule_violation(name, (*v)(i));
      if (!why.empty()) {
        throw std::invalid_argument(std::string(name) + ": " + why + ", got " + shortest((*v)(i)));
      }
    }
  }
}

namespace {

// The anti-windup registry: one row per AntiWindupMethod, in enum order; a row says how the
// method forms joint i's integrator input x_i from e_i and the previous step's clamp (see
// controller.hpp). Adding a method: an enumerator, a row, a line in docs/simulator.md.
struct AntiWindupRow {
  AntiWindupDescription description;
  // x_i from e_i, ki_i, τ_cmd,i − τ_i, Δv_i and 1 / (ki_i T_t^λ_i); null: x_i = e_i.
  double (*input)(double e, double ki, double excess_torque, double excess_accel,
                  double tracking_gain);
};

constexpr AntiWindupRow kAntiWindup[] = {
    {{AntiWindupMethod::kNone, "none", "the integrator always integrates e (the paper)", false},
     nullptr},
    {{AntiWindupMethod::kConditional, "conditional",
      "integrator input 0 while the previous step's clamp is active and ki e pushes further out",
      false},
     [](double e, double ki, double excess_torque, double, double) {
       return ki * e * excess_torque > 0.0 ? 0.0 : e;
     }},
    {{AntiWindupMethod::kBackCalculation, "back-calculation",
      "integrator input e + (tau - tau_cmd) / (M_ii ki T_t^lambda) (Astrom & Hagglund tracking)",
      true},
     [](double e, double, double, double excess_accel, double tracking_gain) {
       return e + tracking_gain * excess_accel;
     }},
};
constexpr bool rows_follow_enum() {
  int i = 0;
  for (const AntiWindupRow& row : kAntiWindup) {
    if (static_cast<int>(row.description.method) != i++) return false;
  }
  return true;
}
static_assert(rows_follow_enum(), "kAntiWindup rows follow AntiWindupMethod");

const AntiWindupRow* find_row(AntiWindupMethod method) {
  for (const AntiWindupRow& row : kAntiWindup) {
    if (row.description.method == method) return &row;
  }
  return nullptr;
}

}  // namespace

namespace detail {

AntiWindupInput anti_windup_input(AntiWindupMethod method) {
  return find_row(method)->input;
}

double anti_windup_tracking_gain(const AntiWindup& anti_windup, double ki, double lambda) {
  // ki I^λ (Δv / (ki T_t^λ)) = I^λ Δv / T_t^λ, so that while clamped the integral term
  // relaxes like 1 / (1 + (s T_t)^λ), a (fractional) first-order lag of time constant T_t;
  // for λ = 1 exactly Åström & Hägglund's d/dt (ki I e) = ki e + Δv / T_t. Units: Δv rad/s²,
  // ki 1/s^(2+λ), T_t^λ s^λ, so the correction is in rad like e.
  if (anti_windup.method != AntiWindupMethod::kBackCalculation || ki == 0.0) return 0.0;
  return 1.0 / (ki * std::pow(anti_windup.tracking_time, lambda));
}

}  // namespace detail

std::span<const AntiWindupDescription> registered_anti_windup() {
  static const auto descriptions = [] {
    std::array<AntiWindupDescription, std::size(kAntiWindup)> d{};
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = kAntiWindup[i].description;
    return d;
  }();
  return descriptions;
}

std::string anti_windup_names(std::string_view separator) {
  std::string out;
  for (const AntiWindupRow& row : kAntiWindup) {
    if (!out.empty()) out += separator;
    out += row.description.name;
  }
  return out;
}

AntiWindupMethod parse_anti_windup(std::string_view name) {
  for (const AntiWindupRow& row : kAntiWindup) {
    if (row.description.name == name) return row.description.method;
  }
  throw std::invalid_argument("anti_windup.method: unknown name '" + std::string(name) +
                              "' (expected " + anti_windup_names() + ")");
}

std::string_view to_string(AntiWindupMethod method) {
  const AntiWindupRow* row = find_row(method);
  if (row == nullptr) throw std::invalid_argument("anti_windup.method: not a registered method");
  return row->description.name;
}

std::string anti_windup_violation(const AntiWindup& a) {
  const AntiWindupRow* row = find_row(a.method);
  if (row == nullptr) return "anti_windup.method: not a registered method";
  if (row->description.needs_tracking_time &&
      !(a.tracking_time > 0.0 && std::isfinite(a.tracking_time))) {
    return "anti_windup.tracking_time: must be > 0 and finite for " +
           std::string(row->description.name) + ", got " + std::to_string(a.tracking_time);
  }
  return "";
}

namespace {

OperatorSpec integral_spec(double lambda, const OperatorOptions& o) {
  return {.kind = OperatorKind::kIntegral,
          .order = lambda,
          .method = o.method,
          .step = o.control_period,
          .horizon = o.horizon,
          .epsilon = o.epsilon};
}

FractionalOperator make_derivative(double mu, const OperatorOptions& o) {
  if (o.derivative_input == DerivativeInput::kVelocity) {
    if (o.definition != Definition::kCaputo) {
      throw std::invalid_argument(
          "definition: the velocity-input derivative is Caputo by construction; use "
          "derivative_input: signal for riemann-liouville");
    }
    return make_velocity_derivative(mu, o.method, o.control_period, o.horizon, o.epsilon);
  }
  return make_operator({.kind = OperatorKind::kDerivative,
                        .order = mu,
                        .method = o.method,
                        .step = o.control_period,
                        .horizon = o.horizon,
                        .epsilon = o.epsilon,
                        .definition = o.definition,
                        .input = DerivativeInput::kSignal});
}

// Index of the first joint j < i with the same value, or -1.
int same_as_earlier(const JointVector& v, int i) {
  for (int j = 0; j < i; ++j) {
    if (v(j) == v(i)) return j;
  }
  return -1;
}

}  // namespace

OperatorBank OperatorBank::build(const Gains& gains, const OperatorOptions& options) {
  validate(gains, gains.dof());
  OperatorBank bank;
  bank.options_ = options;
  bank.lambda_ = gains.lambda;
  bank.mu_ = gains.mu;
  for (int i = 0; i < gains.dof(); ++i) {
    const int li = same_as_earlier(gains.lambda, i);
    bank.integrals_.push_back(li >= 0 ? bank.integrals_[li]
                                      : make_operator(integral_spec(gains.lambda(i), options)));
    const int mi = same_as_earlier(gains.mu, i);
    bank.derivatives_.push_back(mi >= 0 ? bank.derivatives_[mi]
                                        : make_derivative(gains.mu(i), options));
  }
  return bank;
}

bool OperatorBank::matches(const Gains& gains, const OperatorOptions& o) const {
  return gains.lambda.size() == lambda_.size() && gains.lambda == lambda_ && gains.mu == mu_ &&
         o.method == options_.method && o.definition == options_.definition &&
         o.derivative_input == options_.derivative_input &&
         o.control_period == options_.control_period && o.horizon == options_.horizon &&
         o.epsilon == options_.epsilon;
}

namespace {

static_assert(kMaxDof <= SoeQuadratureBatch::kMaxChannels, "a batch must hold every joint");

// The soe quadrature every operator of `ops` is, when they are all the same plain soe operator
// (one order for all joints: a bank builds equal orders once and copies them), else null.
const SoeQuadrature* shared_soe(const std::vector<FractionalOperator>& ops) {
  if (ops.empty() || ops.front().bare_soe() == nullptr) return nullptr;
  for (const FractionalOperator& op : ops) {
    if (op.spec().order != ops.front().spec().order) return nullptr;
  }
  return ops.front().bare_soe();
}

// Advances one term's operators: as a batch when there is one, else joint by joint.
void step_term(std::optional<SoeQuadratureBatch>& batch, std::vector<FractionalOperator>& ops,
               const double* x, double* y, int n) {
  if (batch) {
    batch->step(x, y);
    return;
  }
  for (int i = 0; i < n; ++i) y[i] = ops[static_cast<std::size_t>(i)].step(x[i]);
}

}  // namespace

namespace {

// The bank must hold, per joint, an I^λ_i and a D^μ_i operator: a bank built for other gains
// would run the wrong fractional orders of eq. (11) without any other sign.
const Gains& checked(const Gains& gains, const OperatorBank& bank) {
  validate(gains, gains.dof());
  const std::size_t n = static_cast<std::size_t>(gains.dof());
  if (bank.integrals().size() != n || bank.derivatives().size() != n) {
    throw std::invalid_argument("operator bank: built for " +
                                std::to_string(bank.integrals().size()) +
                                " joints, the gains have " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double lambda = gains.lambda(static_cast<Eigen::Index>(i));
    const double mu = gains.mu(static_cast<Eigen::Index>(i));
    if (bank.integrals()[i].spec().order != lambda) {
      throw std::invalid_argument("operator bank: joint " + std::to_string(i + 1) +
                                  " integral order " +
                                  std::to_string(bank.integrals()[i].spec().order) +
                                  " differs from lambda " + std::to_string(lambda));
    }
    if (bank.derivatives()[i].spec().order != mu) {
      throw std::invalid_argument("operator bank: joint " + std::to_string(i + 1) +
                                  " derivative order " +
                                  std::to_string(bank.derivatives()[i].spec().order) +
                                  " differs from mu " + std::to_string(mu));
    }
  }
  return gains;
}

const AntiWindup& checked(const AntiWindup& a) {
  const std::string why = anti_windup_violation(a);
  if (!why.empty()) throw std::invalid_argument(why);
  return a;
}

}  // namespace

FopidLaw::FopidLaw(const Gains& gains, const OperatorBank& bank, const AntiWindup& anti_windup)
    : gains_(checked(gains, bank)),
      velocity_input_(bank.options().derivative_input == DerivativeInput::kVelocity),
      anti_windup_(checked(anti_windup)),
      integrator_input_(detail::anti_windup_input(anti_windup_.method)) {
  const int n = gains.dof();
  for (int i = 0; i < n; ++i) {  // back-calculation's 1 / (ki T_t^λ), else 0
    tracking_gain_[i] =
        detail::anti_windup_tracking_gain(anti_windup_, gains.ki(i), gains.lambda(i));
  }
  if (const SoeQuadrature* soe = shared_soe(bank.integrals())) {
    integral_batch_.emplace(*soe, n);
  } else {
    integrals_ = bank.integrals();
  }
  if (const SoeQuadrature* soe = shared_soe(bank.derivatives())) {
    derivative_batch_.emplace(*soe, n);
  } else {
    derivatives_ = bank.derivatives();
  }
}

void FopidLaw::step(const ReferenceSample& reference, const JointVector& q_measured,
                    const JointVector& qd_measured, JointVector& v) {
  const int n = gains_.dof();
  // Zeroed: with the anti-windup branch inlined, g++ 12 cannot see that the batch reads only
  // the first n entries (-Wmaybe-uninitialized).
  double e[kMaxDof] = {}, e_dot[kMaxDof] = {}, integral[kMaxDof], derivative[kMaxDof];
  for (int i = 0; i < n; ++i) {
    e[i] = reference.position(i) - q_measured(i);
    e_dot[i] = reference.velocity(i) - qd_measured(i);
  }
  if (integrator_input_ == nullptr) {
    step_term(integral_batch_, integrals_, e, integral, n);  // I^λ e
  } else {
    double x[kMaxDof] = {};  // the integrator's input, from the previous step's clamp
    for (int i = 0; i < n; ++i) {
      x[i] = integrator_input_(e[i], gains_.ki(i), excess_torque_[i], excess_accel_[i],
                               tracking_gain_[i]);
    }
    step_term(integral_batch_, integrals_, x, integral, n);  // I^λ x
  }
  step_term(derivative_batch_, derivatives_, velocity_input_ ? e_dot : e, derivative, n);  // D^μ e
  v.resize(n);
  for (int i = 0; i < n; ++i) {
    v(i) = reference.acceleration(i) + gains_.kp(i) * e[i] + gains_.ki(i) * integral[i] +
           gains_.kd(i) * derivative[i];  // eq. (11), u = −(v − q̈_d)
  }
}

void FopidLaw::saturation_feedback(const JointVector& tau_commanded, const JointVector& tau_applied,
                                   const JointMatrix& model_mass) {
  if (integrator_input_ == nullptr) return;
  const int n = gains_.dof();
  // Δv_i = −Δτ_i / M̂_ii: the change of v_i alone that brings τ_cmd,i = Σ_j M̂_ij v_j + N̂_i to
  // the limit (∂τ_cmd,i/∂v_i = M̂_ii > 0: M̂ is positive definite). Zero on joints within the
  // limits, so back-calculation leaves them alone.
  for (int i = 0; i < n; ++i) {
    detail::clamp_feedback(tau_commanded(i), tau_applied(i), model_mass(i, i), excess_torque_[i],
                           excess_accel_[i]);
  }
}

void saturate(const JointVector& tau_commanded, const JointVector& limit, JointVector& tau) {
  tau.resize(tau_commanded.size());
  for (int i = 0; i < tau.size(); ++i) {
    const double c = std::isnan(tau_commanded(i)) ? 0.0 : tau_commanded(i);
    const double l = limit(i);
    tau(i) = (l > 0.0 && std::isfinite(l)) ? std::clamp(c, -l, l) : c;
  }
}

}  // namespace fopid
