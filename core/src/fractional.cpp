// Factory, validation and input conditioning of FractionalOperator (fractional.hpp).
#include "fopid/fractional.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace fopid {
namespace {

void require(bool ok, const char* name, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": " + what);
}

std::size_t expected_steps(const OperatorSpec& spec) {
  return static_cast<std::size_t>(std::min(spec.horizon / spec.step, 1e7)) + 2;
}

}  // namespace

Method parse_method(std::string_view name) {
  if (name == "soe") return Method::kSoe;
  if (name == "direct") return Method::kDirect;
  if (name == "gl") return Method::kGrunwaldLetnikov;
  if (name == "oustaloup") return Method::kOustaloup;
  if (name == "refined-oustaloup") return Method::kRefinedOustaloup;
  throw std::invalid_argument("method: unknown name '" + std::string(name) +
                              "' (expected soe, direct, gl, oustaloup, refined-oustaloup)");
}

std::string_view to_string(Method method) {
  switch (method) {
    case Method::kSoe:
      return "soe";
    case Method::kDirect:
      return "direct";
    case Method::kGrunwaldLetnikov:
      return "gl";
    case Method::kOustaloup:
      return "oustaloup";
    case Method::kRefinedOustaloup:
      return "refined-oustaloup";
  }
  throw std::invalid_argument("method: invalid enumerator");
}

void validate(const OperatorSpec& spec) {
  const double q = spec.order;
  if (spec.kind == OperatorKind::kIntegral) {
    require(std::isfinite(q) && q > 0.0 && q <= 1.0, "order", "integral order must be in (0, 1]");
  } else {
    require(std::isfinite(q) && q > 0.0 && q < 2.0, "order", "derivative order must be in (0, 2)");
  }
  require(std::isfinite(spec.step) && spec.step > 0.0, "step", "must be finite and > 0");
  require(std::isfinite(spec.horizon) && spec.horizon >= spec.step, "horizon",
          "must be finite and >= step");
  require(std::isfinite(spec.epsilon) && spec.epsilon >= 1e-15 && spec.epsilon <= 1e-2, "epsilon",
          "must be in [1e-15, 1e-2]");
  (void)to_string(spec.method);
  if (spec.method == Method::kOustaloup || spec.method == Method::kRefinedOustaloup) {
    const OustaloupBand& b = spec.band;
    require(std::isfinite(b.low) && b.low > 0.0, "band.low", "must be finite and > 0");
    require(std::isfinite(b.high) && b.high > b.low, "band.high", "must be finite and > band.low");
    require(b.high < std::numbers::pi / spec.step, "band.high",
            "must be below the Nyquist frequency pi/step");
    require(b.order >= 1 && b.order <= 20, "band.order", "must be in [1, 20]");
  }
  if (spec.input == DerivativeInput::kVelocity) {
    require(spec.kind == OperatorKind::kDerivative, "input",
            "velocity input is only meaningful for derivatives");
    require(spec.definition == Definition::kCaputo, "definition",
            "a derivative computed from the measured velocity is Caputo by construction");
  }
}

FractionalOperator::FractionalOperator(OperatorSpec spec, Core core, Conditioning conditioning)
    : spec_(std::move(spec)), core_(std::move(core)), cond_(conditioning) {}

namespace {

using Core = std::variant<Identity, TrapezoidIntegrator, BackwardDifference, SoeQuadrature,
                          DirectQuadrature, GrunwaldLetnikov, IirCascade>;

// I^λ on the raw input, λ ∈ (0,1].
Core integral_core(const OperatorSpec& s, double lambda) {
  if (lambda == 1.0) return TrapezoidIntegrator(s.step);
  const ProductRule rule{lambda, LocalRule::kProductTrapezoid, s.step};
  switch (s.method) {
    case Method::kSoe:
      return SoeQuadrature(rule, SoeKernel::build(lambda, s.step, s.horizon, s.epsilon));
    case Method::kDirect:
      return DirectQuadrature(rule, expected_steps(s));
    case Method::kGrunwaldLetnikov:
      return GrunwaldLetnikov(-lambda, s.step, expected_steps(s));
    case Method::kOustaloup:
      return IirCascade::oustaloup(-lambda, s.step, s.band);
    case Method::kRefinedOustaloup:
      return IirCascade::refined_oustaloup_integral(lambda, s.step, s.band);
  }
  throw std::invalid_argument("method: invalid enumerator");
}

// Caputo D^ν for ν ∈ (0,1) (L1 for the quadratures, s^ν for the filters, GL of order ν).
Core derivative_core(const OperatorSpec& s, double nu) {
  const ProductRule rule{1.0 - nu, LocalRule::kL1, s.step};
  switch (s.method) {
    case Method::kSoe:
      return SoeQuadrature(rule, SoeKernel::build(1.0 - nu, s.step, s.horizon, s.epsilon));
    case Method::kDirect:
      return DirectQuadrature(rule, expected_steps(s));
    case Method::kGrunwaldLetnikov:
      return GrunwaldLetnikov(nu, s.step, expected_steps(s));
    case Method::kOustaloup:
      return IirCascade::oustaloup(nu, s.step, s.band);
    case Method::kRefinedOustaloup:
      return IirCascade::refined_oustaloup(nu, s.step, s.band);
  }
  throw std::invalid_argument("method: invalid enumerator");
}

bool is_quadrature(Method m) {
  return m == Method::kSoe || m == Method::kDirect;
}

}  // namespace

FractionalOperator make_operator(const OperatorSpec& spec) {
  validate(spec);
  FractionalOperator::Conditioning cond;
  cond.h = spec.step;
  const double q = spec.order;
  const bool caputo = spec.definition == Definition::kCaputo;
  if (spec.kind == OperatorKind::kIntegral) return {spec, integral_core(spec, q), cond};

  if (spec.input == DerivativeInput::kVelocity) {  // D^μ e = D^(μ-1) ė, Caputo
    if (q == 1.0) return {spec, Identity{}, cond};
    if (q < 1.0) return {spec, integral_core(spec, 1.0 - q), cond};
    cond.subtract_initial = !is_quadrature(spec.method);
    return {spec, derivative_core(spec, q - 1.0), cond};
  }

  if (q == 1.0) return {spec, BackwardDifference(spec.step), cond};
  if (spec.method == Method::kGrunwaldLetnikov) {  // GL handles any order on the raw signal
    cond.subtract_initial = caputo;
    cond.subtract_slope = caputo && q > 1.0;
    return {spec, GrunwaldLetnikov(q, spec.step, expected_steps(spec)), cond};
  }
  if (q < 1.0) {
    if (is_quadrature(spec.method)) {
      cond.rl_order = caputo ? 0.0 : q;
    } else {
      cond.subtract_initial = caputo;
    }
    return {spec, derivative_core(spec, q), cond};
  }
  // μ ∈ (1,2) from the signal: backward-difference velocity, then D^(μ-1).
  cond.difference = true;
  if (is_quadrature(spec.method)) {
    cond.rl_order = caputo ? 0.0 : q;
  } else {
    cond.subtract_initial = caputo;
  }
  return {spec, derivative_core(spec, q - 1.0), cond};
}

FractionalOperator make_velocity_derivative(double mu, Method method, double step, double horizon,
                                            double epsilon) {
  OperatorSpec spec;
  spec.kind = OperatorKind::kDerivative;
  spec.order = mu;
  spec.method = method;
  spec.step = step;
  spec.horizon = horizon;
  spec.epsilon = epsilon;
  spec.input = DerivativeInput::kVelocity;
  return make_operator(spec);
}

double FractionalOperator::rl_term(std::size_t n) const {
  if (cond_.rl_order == 0.0 || n == 0) return 0.0;
  const double mu = cond_.rl_order;
  const double t = static_cast<double>(n) * cond_.h;
  double term = x0_ * std::pow(t, -mu) / std::tgamma(1.0 - mu);
  if (mu > 1.0) term += v0_ * std::pow(t, 1.0 - mu) / std::tgamma(2.0 - mu);
  return term;
}

double FractionalOperator::step(double input) {
  const std::size_t n = n_;
  if (n == 0) x0_ = input;
  if (n == 1) v0_ = (input - x0_) / cond_.h;
  double y = 0.0;
  auto feed = [this](double u) { return std::visit([u](auto& c) { return c.step(u); }, core_); };
  if (cond_.difference) {
    if (n > 0) {
      double v = (input - prev_input_) / cond_.h;
      if (n == 1) u0_ = v;
      if (cond_.subtract_initial) v -= u0_;
      if (n == 1) feed(v);  // the core's sample 0 is v_0 := v_1
      y = feed(v);
    }
  } else {
    double u = input;
    if (n == 0) u0_ = input;
    if (cond_.subtract_initial) u -= u0_;
    if (cond_.subtract_slope && n > 0) u -= v0_ * static_cast<double>(n) * cond_.h;
    y = feed(u);
  }
  y += rl_term(n);
  prev_input_ = input;
  ++n_;
  return y;
}

double FractionalOperator::evaluate(double input) const {
  const std::size_t n = n_;
  const double x0 = n == 0 ? input : x0_;
  const double v0 = n == 1 ? (input - x0_) / cond_.h : v0_;
  auto peek = [this](double u) {
    return std::visit([u](const auto& c) { return c.evaluate(u); }, core_);
  };
  double y = 0.0;
  if (cond_.difference) {
    if (n > 0) {
      double v = (input - prev_input_) / cond_.h;
      const double u0 = n == 1 ? v : u0_;
      if (cond_.subtract_initial) v -= u0;
      if (n == 1) {
        Core copy = core_;  // once per run: feed sample 0 into a scratch copy
        std::visit([v](auto& c) { c.step(v); }, copy);
        y = std::visit([v](const auto& c) { return c.evaluate(v); }, copy);
      } else {
        y = peek(v);
      }
    }
  } else {
    double u = input;
    if (cond_.subtract_initial) u -= (n == 0 ? input : u0_);
    if (cond_.subtract_slope && n > 0) u -= v0 * static_cast<double>(n) * cond_.h;
    y = peek(u);
  }
  if (cond_.rl_order != 0.0 && n > 0) {
    const double mu = cond_.rl_order;
    const double t = static_cast<double>(n) * cond_.h;
    y += x0 * std::pow(t, -mu) / std::tgamma(1.0 - mu);
    if (mu > 1.0) y += v0 * std::pow(t, 1.0 - mu) / std::tgamma(2.0 - mu);
  }
  return y;
}

void FractionalOperator::reset() {
  std::visit([](auto& c) { c.reset(); }, core_);
  n_ = 0;
  x0_ = v0_ = u0_ = prev_input_ = 0.0;
}

const SoeQuadrature* FractionalOperator::bare_soe() const {
  const bool bare = !cond_.difference && !cond_.subtract_initial && !cond_.subtract_slope &&
                    cond_.rl_order == 0.0;
  return bare ? std::get_if<SoeQuadrature>(&core_) : nullptr;
}

std::size_t FractionalOperator::modes() const {
  if (const auto* soe = std::get_if<SoeQuadrature>(&core_)) return soe->modes();
  if (const auto* iir = std::get_if<IirCascade>(&core_)) return iir->sections();
  return 0;
}

}  // namespace fopid
