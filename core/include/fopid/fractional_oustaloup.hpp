// Oustaloup and refined Oustaloup approximations of s^r, discretised by Tustin.
//
// What it is for
//   The frequency-domain alternative to the time-domain quadratures: s^r is replaced by a
//   rational filter that matches it inside a band [ω_b, ω_h] (rad/s), and run as an IIR filter.
//   Defaults follow FOMCON (oustapp: ω_b = 1e-3, ω_h = 1e3, N = 5, i.e. 2N+1 zeros and poles).
//
//   Oustaloup (Oustaloup et al. 2000, IEEE TCAS-I 47(1), eq. (4)), r ∈ (-1,1):
//     G(s) = ω_h^r Π_{k=-N}^{N} (s + ω'_k)/(s + ω_k),                                  (O1)
//     ω'_k = ω_b (ω_h/ω_b)^((k+N+(1-r)/2)/(2N+1)),  ω_k = ω_b (ω_h/ω_b)^((k+N+(1+r)/2)/(2N+1)).
//   Refined Oustaloup (Xue, Zhao & Chen 2006, "A modified approximation method of fractional
//   order system", ICMA; FOMCON new_fod), r ∈ (0,1), b = 10, d = 9:
//     G(s) = (d ω_h/b)^r (d s² + b ω_h s)/(d(1-r) s² + b ω_h s + d r) · Π (s + ω'_k)/(s + ω_k).
//     (O2)
//   Integrals s^-λ with the refined method use s^(1-λ)/s, the s in the numerator of (O2)
//   cancelling the integrator exactly (so the filter stays stable).
//
//   Tustin, s = (2/h)(z-1)/(z+1), is applied section by section (first-order sections, one
//   biquad for (O2)); the cascade is numerically robust across the six decades of the band.
//   Usage: IirCascade::oustaloup(r, h, band) / refined_oustaloup(...) / refined_oustaloup_integral,
//   then step(x) per sample; frequency_response(ω) gives the discrete H(e^{jωh}).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace fopid {

struct OustaloupBand {
  double low = 1e-3;  // ω_b [rad/s]
  double high = 1e3;  // ω_h [rad/s], must stay below the Nyquist frequency π/h
  int order = 5;      // N: 2N+1 zeros and poles
};

// y = b0 x + b1 x[-1] + b2 x[-2] - a1 y[-1] - a2 y[-2] (a0 normalised to 1).
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  std::complex<double> response(std::complex<double> z) const;
};

class IirCascade {
 public:
  static IirCascade oustaloup(double r, double h, const OustaloupBand& band);
  static IirCascade refined_oustaloup(double r, double h, const OustaloupBand& band);
  static IirCascade refined_oustaloup_integral(double lambda, double h, const OustaloupBand& band);

  double step(double x);
  double evaluate(double x) const;
  void reset();
  std::complex<double> frequency_response(double omega) const;  // H(e^{jωh}), ω in rad/s
  std::size_t sections() const { return sections_.size(); }
  // What step() applies, in order: the input gain, then each section (the batched simulation
  // runs these coefficients on SIMD lanes with the same operations).
  double gain() const { return gain_; }
  const std::vector<Biquad>& section_coefficients() const { return sections_; }

 private:
  struct State {
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  };
  IirCascade(double h, double gain) : h_(h), gain_(gain) {}
  void add_first_order(double zero, double pole);  // (s + zero)/(s + pole)
  void add_second_order(double n2, double n1, double n0, double d2, double d1, double d0);
  void add_oustaloup_product(double r, const OustaloupBand& band);

  double h_;
  double gain_;
  std::vector<Biquad> sections_;
  std::vector<State> state_;
};

}  // namespace fopid
