// FOPID law (eq. (11)) and computed torque (eq. (12)).
#include "fopid/controller.hpp"

#include <algorithm>
#include <cmath>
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
        throw std::invalid_argument(std::string(name) + ": " + why + ", got " +
                                    std::to_string((*v)(i)));
      }
    }
  }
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

}  // namespace

FopidLaw::FopidLaw(const Gains& gains, const OperatorBank& bank)
    : gains_(checked(gains, bank)),
      velocity_input_(bank.options().derivative_input == DerivativeInput::kVelocity) {
  const int n = gains.dof();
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
  double e[kMaxDof], e_dot[kMaxDof], integral[kMaxDof], derivative[kMaxDof];
  for (int i = 0; i < n; ++i) {
    e[i] = reference.position(i) - q_measured(i);
    e_dot[i] = reference.velocity(i) - qd_measured(i);
  }
  step_term(integral_batch_, integrals_, e, integral, n);                                  // I^λ e
  step_term(derivative_batch_, derivatives_, velocity_input_ ? e_dot : e, derivative, n);  // D^μ e
  v.resize(n);
  for (int i = 0; i < n; ++i) {
    v(i) = reference.acceleration(i) + gains_.kp(i) * e[i] + gains_.ki(i) * integral[i] +
           gains_.kd(i) * derivative[i];  // eq. (11), u = −(v − q̈_d)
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
