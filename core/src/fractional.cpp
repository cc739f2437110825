// Factory, validation and input conditioning of FractionalOperator (fractional.hpp).
#include "fopid/fractional.hpp"

#include <array>
#include <cmath>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace fopid {
namespace {

using Core = std::variant<Identity, TrapezoidIntegrator, BackwardDifference, SoeQuadrature,
                          DirectQuadrature, GrunwaldLetnikov, IirCascade>;

// ---------------------------------------------------------------------------------------------
// The method registry: every fractional-operator method is one row of kMethods (see "Adding a
// method" in fractional.hpp). parse_method, to_string, method_names, registered_methods,
// validate and make_operator are all derived from it.

// Per method, the cores of the non-integer operators the FOPID law of eq. (11) needs:
//   integral(s, λ)     I^λ on the raw input, λ ∈ (0,1);
//   derivative(s, ν)   Caputo D^ν, ν ∈ (0,1) (orders in (1,2) and RL are built on top of it);
//   signal(s, μ)       optional: D^μ of any μ ∈ (0,2) on the raw signal, in one core, fed
//                      u − u_0 (and − v_0 t for μ > 1) for Caputo; replaces the composition.
// quadrature: a product quadrature (exact for x_0 != 0 as Caputo; the RL derivative adds the
// x_0 t^-μ/Γ(1-μ) term), else a filter fed u − u_0 for Caputo. uses_band: OperatorSpec::band
// is the method's parameter and is validated.
struct MethodEntry {
  MethodDescription about;
  bool quadrature;
  bool uses_band;
  Core (*integral)(const OperatorSpec& s, double lambda);
  Core (*derivative)(const OperatorSpec& s, double nu);
  Core (*signal)(const OperatorSpec& s, double mu);
};

std::size_t expected_steps(const OperatorSpec& spec);

ProductRule trapezoid(const OperatorSpec& s, double lambda) {
  return {lambda, LocalRule::kProductTrapezoid, s.step};
}
ProductRule l1(const OperatorSpec& s, double nu) {
  return {1.0 - nu, LocalRule::kL1, s.step};
}

constexpr MethodEntry kMethods[] = {
    {{Method::kSoe, "soe", "product quadrature, history as a sum of exponentials, O(modes)"},
     true,
     false,
     [](const OperatorSpec& s, double lambda) -> Core {
       return SoeQuadrature(trapezoid(s, lambda),
                            SoeKernel::build(lambda, s.step, s.horizon, s.epsilon));
     },
     [](const OperatorSpec& s, double nu) -> Core {
       return SoeQuadrature(l1(s, nu), SoeKernel::build(1.0 - nu, s.step, s.horizon, s.epsilon));
     },
     nullptr},
    {{Method::kDirect, "direct", "the same product quadrature, exact full-memory history, O(n)"},
     true,
     false,
     [](const OperatorSpec& s, double lambda) -> Core {
       return DirectQuadrature(trapezoid(s, lambda), expected_steps(s));
     },
     [](const OperatorSpec& s, double nu) -> Core {
       return DirectQuadrature(l1(s, nu), expected_steps(s));
     },
     nullptr},
    {{Method::kGrunwaldLetnikov, "gl", "Grünwald–Letnikov, full memory, O(n)"},
     false,
     false,
     [](const OperatorSpec& s, double lambda) -> Core {
       return GrunwaldLetnikov(-lambda, s.step, expected_steps(s));
     },
     [](const OperatorSpec& s, double nu) -> Core {
       return GrunwaldLetnikov(nu, s.step, expected_steps(s));
     },
     [](const OperatorSpec& s, double mu) -> Core {  // GL handles any order on the raw signal
       return GrunwaldLetnikov(mu, s.step, expected_steps(s));
     }},
    {{Method::kOustaloup, "oustaloup", "Oustaloup filter (FOMCON defaults), Tustin, IIR"},
     false,
     true,
     [](const OperatorSpec& s, double lambda) -> Core {
       return IirCascade::oustaloup(-lambda, s.step, s.band);
     },
     [](const OperatorSpec& s, double nu) -> Core {
       return IirCascade::oustaloup(nu, s.step, s.band);
     },
     nullptr},
    {{Method::kRefinedOustaloup, "refined-oustaloup",
      "refined Oustaloup (Xue et al. 2006, FOMCON new_fod), Tustin, IIR"},
     false,
     true,
     [](const OperatorSpec& s, double lambda) -> Core {
       return IirCascade::refined_oustaloup_integral(lambda, s.step, s.band);
     },
     [](const OperatorSpec& s, double nu) -> Core {
       return IirCascade::refined_oustaloup(nu, s.step, s.band);
     },
     nullptr},
};

// Row i is enumerator i, so entry() is an index and every enumerator has a row.
constexpr bool rows_in_enum_order() {
  for (std::size_t i = 0; i < std::size(kMethods); ++i) {
    if (static_cast<std::size_t>(kMethods[i].about.method) != i) return false;
    if (kMethods[i].integral == nullptr || kMethods[i].derivative == nullptr) return false;
  }
  return true;
}
static_assert(rows_in_enum_order(), "kMethods: one row per Method enumerator, in enum order");

const MethodEntry& entry(Method method) {
  const auto i = static_cast<std::size_t>(method);
  if (i >= std::size(kMethods)) throw std::invalid_argument("method: invalid enumerator");
  return kMethods[i];
}

void require(bool ok, const char* name, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": " + what);
}

std::size_t expected_steps(const OperatorSpec& spec) {
  return static_cast<std::size_t>(std::min(spec.horizon / spec.step, 1e7)) + 2;
}

}  // namespace

std::span<const MethodDescription> registered_methods() {
  static const auto all = [] {
    std::array<MethodDescription, std::size(kMethods)> a{};
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = kMethods[i].about;
    return a;
  }();
  return all;
}

std::string method_names(std::string_view separator) {
  std::string list;
  for (const MethodEntry& m : kMethods) {
    if (!list.empty()) list += separator;
    list += m.about.name;
  }
  return list;
}

Method parse_method(std::string_view name) {
  for (const MethodEntry& m : kMethods) {
    if (m.about.name == name) return m.about.method;
  }
  throw std::invalid_argument("method: unknown name '" + std::string(name) + "' (expected " +
                              method_names() + ")");
}

std::string_view to_string(Method method) {
  return entry(method).about.name;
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
  // As the scenario's horizon: a kernel's construction grows with the decades it spans.
  require(spec.horizon / spec.step <= 1e8, "horizon", "must be at most 1e8 steps");
  require(std::isfinite(spec.epsilon) && spec.epsilon >= 1e-15 && spec.epsilon <= 1e-2, "epsilon",
          "must be in [1e-15, 1e-2]");
  if (entry(spec.method).uses_band) {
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

FractionalOperator make_operator(const OperatorSpec& spec) {
  validate(spec);
  const MethodEntry& m = entry(spec.method);
  FractionalOperator::Conditioning cond;
  cond.h = spec.step;
  const double q = spec.order;
  const bool caputo = spec.definition == Definition::kCaputo;
  // I^λ on the raw input; λ = 1 is exactly the integer PID's trapezoidal integral.
  auto integral = [&](double lambda) -> Core {
    if (lambda == 1.0) return TrapezoidIntegrator(spec.step);
    return m.integral(spec, lambda);
  };
  if (spec.kind == OperatorKind::kIntegral) return {spec, integral(q), cond};

  if (spec.input == DerivativeInput::kVelocity) {  // D^μ e = D^(μ-1) ė, Caputo
    if (q == 1.0) return {spec, Identity{}, cond};
    if (q < 1.0) return {spec, integral(1.0 - q), cond};
    cond.subtract_initial = !m.quadrature;
    return {spec, m.derivative(spec, q - 1.0), cond};
  }

  if (q == 1.0) return {spec, BackwardDifference(spec.step), cond};
  if (m.signal != nullptr) {  // one core for any order on the raw signal
    cond.subtract_initial = caputo;
    cond.subtract_slope = caputo && q > 1.0;
    return {spec, m.signal(spec, q), cond};
  }
  if (m.quadrature) {
    cond.rl_order = caputo ? 0.0 : q;
  } else {
    cond.subtract_initial = caputo;
  }
  if (q < 1.0) return {spec, m.derivative(spec, q), cond};
  // μ ∈ (1,2) from the signal: backward-difference velocity, then D^(μ-1).
  cond.difference = true;
  return {spec, m.derivative(spec, q - 1.0), cond};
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
  return bare<SoeQuadrature>();
}

std::size_t FractionalOperator::modes() const {
  if (const auto* soe = std::get_if<SoeQuadrature>(&core_)) return soe->modes();
  if (const auto* iir = std::get_if<IirCascade>(&core_)) return iir->sections();
  return 0;
}

}  // namespace fopid
