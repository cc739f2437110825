// Oustaloup / refined Oustaloup filters and their Tustin IIR cascade (fractional_oustaloup.hpp).
#include "fopid/fractional_oustaloup.hpp"

#include <cmath>

namespace fopid {
namespace {

constexpr double kRefinedB = 10.0;  // FOMCON new_fod defaults
constexpr double kRefinedD = 9.0;

}  // namespace

std::complex<double> Biquad::response(std::complex<double> z) const {
  const std::complex<double> zi = 1.0 / z;
  return (b0 + zi * (b1 + zi * b2)) / (1.0 + zi * (a1 + zi * a2));
}

// Tustin of (n2 s² + n1 s + n0)/(d2 s² + d1 s + d0), s = c (z-1)/(z+1), c = 2/h: multiply by
// (z+1)² and collect powers of z^-1.
void IirCascade::add_second_order(double n2, double n1, double n0, double d2, double d1,
                                  double d0) {
  const double c = 2.0 / h_, c2 = c * c;
  const double a0 = d2 * c2 + d1 * c + d0;
  Biquad q;
  q.b0 = (n2 * c2 + n1 * c + n0) / a0;
  q.b1 = (2.0 * n0 - 2.0 * n2 * c2) / a0;
  q.b2 = (n2 * c2 - n1 * c + n0) / a0;
  q.a1 = (2.0 * d0 - 2.0 * d2 * c2) / a0;
  q.a2 = (d2 * c2 - d1 * c + d0) / a0;
  sections_.push_back(q);
  state_.emplace_back();
}

// Tustin of (s + zero)/(s + pole): ((c+zero) + (zero-c) z^-1) / ((c+pole) + (pole-c) z^-1).
void IirCascade::add_first_order(double zero, double pole) {
  const double c = 2.0 / h_;
  Biquad q;
  q.b0 = (c + zero) / (c + pole);
  q.b1 = (zero - c) / (c + pole);
  q.a1 = (pole - c) / (c + pole);
  sections_.push_back(q);
  state_.emplace_back();
}

// Π_{k=-N}^{N} (s + ω'_k)/(s + ω_k), eq. (O1).
void IirCascade::add_oustaloup_product(double r, const OustaloupBand& band) {
  const int n = band.order;
  const double ratio = band.high / band.low;
  for (int k = -n; k <= n; ++k) {
    const double base = (k + n + 0.5) / (2.0 * n + 1.0);
    const double zero = band.low * std::pow(ratio, base - 0.5 * r / (2.0 * n + 1.0));
    const double pole = band.low * std::pow(ratio, base + 0.5 * r / (2.0 * n + 1.0));
    add_first_order(zero, pole);
  }
}

IirCascade IirCascade::oustaloup(double r, double h, const OustaloupBand& band) {
  IirCascade f(h, std::pow(band.high, r));
  f.add_oustaloup_product(r, band);
  return f;
}

// Eq. (O2).
IirCascade IirCascade::refined_oustaloup(double r, double h, const OustaloupBand& band) {
  const double b = kRefinedB, d = kRefinedD, wh = band.high;
  IirCascade f(h, std::pow(d * wh / b, r));
  f.add_second_order(d, b * wh, 0.0, d * (1.0 - r), b * wh, d * r);
  f.add_oustaloup_product(r, band);
  return f;
}

// s^-λ = s^(1-λ) / s with (O2) for r = 1-λ; the numerator's s cancels 1/s.
IirCascade IirCascade::refined_oustaloup_integral(double lambda, double h,
                                                  const OustaloupBand& band) {
  const double r = 1.0 - lambda;
  const double b = kRefinedB, d = kRefinedD, wh = band.high;
  IirCascade f(h, std::pow(d * wh / b, r));
  f.add_second_order(0.0, d, b * wh, d * (1.0 - r), b * wh, d * r);
  f.add_oustaloup_product(r, band);
  return f;
}

double IirCascade::evaluate(double x) const {
  double v = gain_ * x;
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Biquad& q = sections_[i];
    const State& s = state_[i];
    v = q.b0 * v + q.b1 * s.x1 + q.b2 * s.x2 - q.a1 * s.y1 - q.a2 * s.y2;
  }
  return v;
}

double IirCascade::step(double x) {
  double v = gain_ * x;
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Biquad& q = sections_[i];
    State& s = state_[i];
    const double y = q.b0 * v + q.b1 * s.x1 + q.b2 * s.x2 - q.a1 * s.y1 - q.a2 * s.y2;
    s.x2 = s.x1;
    s.x1 = v;
    s.y2 = s.y1;
    s.y1 = y;
    v = y;
  }
  return v;
}

void IirCascade::reset() {
  for (State& s : state_) s = State{};
}

std::complex<double> IirCascade::frequency_response(double omega) const {
  const std::complex<double> z = std::polar(1.0, omega * h_);
  std::complex<double> H = gain_;
  for (const Biquad& q : sections_) H *= q.response(z);
  return H;
}

}  // namespace fopid
