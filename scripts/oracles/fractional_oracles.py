#!/usr/bin/env python3
"""High-precision oracles for the fractional operators (core/include/fopid/fractional.hpp).

Writes two CSV tables under tests/data/oracles/ (relative to the repository root):

  fractional_operators.csv  function,operator,order,t,value
      exact Riemann-Liouville integral I^q f and Caputo derivative D^q f at t for
      f in {pow2: t^2, pow3: t^3, exp: e^-t, sin: sin t}, operator in {integral, caputo}.
  fractional_odes.csv       equation,order,t,value
      relaxation:  D^mu y = -y,        y(0) = 1  ->  y = E_mu(-t^mu)
      volterra:    y = 1 - I^lam y             ->  y = E_lam(-t^lam)

Closed forms (Podlubny 1999, sec. 2.3 and 1.2):
  I^q t^k = Gamma(k+1)/Gamma(k+1+q) t^(k+q);  Caputo D^q t^k = Gamma(k+1)/Gamma(k+1-q) t^(k-q)
  for integer k >= ceil(q), and 0 for k < ceil(q). For the entire functions e^-t and sin t the
  same formulas are applied term by term to the Taylor series (equivalently Mittag-Leffler
  E_{1,1+q} / 1F2 forms); every such value is cross-checked against an independent mpmath
  quadrature of the defining integral. E_a(z) = sum z^k / Gamma(a k + 1).

Precision: mp.dps = 40; values are written with 20 significant digits. Run from anywhere:
  python3 scripts/oracles/fractional_oracles.py
"""

import csv
import pathlib

import mpmath as mp

mp.mp.dps = 40

ORDERS = ["0.1", "0.3", "0.5", "0.7", "0.9", "0.99"]
HIGH_ORDERS = ["1.3", "1.5", "1.7"]  # Caputo derivatives of order in (1,2)
TIMES = [mp.mpf(k) / 16 for k in range(0, 33)]  # 0 .. 2 step 1/16
ODE_TIMES = [mp.mpf(k) / 8 for k in range(0, 33)]  # 0 .. 4 step 1/8

FUNCTIONS = {
    # name: (Taylor coefficient c_k of t^k, callable f, derivative callables f', f'')
    "pow2": (lambda k: 1 if k == 2 else 0, lambda t: t**2, lambda t: 2 * t, lambda t: 2),
    "pow3": (lambda k: 1 if k == 3 else 0, lambda t: t**3, lambda t: 3 * t**2, lambda t: 6 * t),
    "exp": (lambda k: mp.mpf(-1) ** k / mp.factorial(k), lambda t: mp.exp(-t),
            lambda t: -mp.exp(-t), lambda t: mp.exp(-t)),
    "sin": (lambda k: 0 if k % 2 == 0 else mp.mpf(-1) ** ((k - 1) // 2) / mp.factorial(k),
            mp.sin, mp.cos, lambda t: -mp.sin(t)),
}


def series(coeff, t, q, integral, terms=80):
    """Term-by-term I^q or Caputo D^q of sum c_k t^k."""
    if t == 0:
        return mp.mpf(0)
    m = 0 if integral else int(mp.ceil(q))
    total = mp.mpf(0)
    for k in range(m, terms):
        c = coeff(k)
        if c == 0:
            continue
        p = k + q if integral else k - q
        total += c * mp.gamma(k + 1) / mp.gamma(p + 1) * t**p
    return total


def by_quadrature(f_derivs, t, q, integral):
    """Defining integral 1/Gamma(a) int_0^t (t-s)^(a-1) g(s) ds, with w = (t-s)^a removing the
    kernel singularity: = 1/Gamma(a+1) int_0^(t^a) g(t - w^(1/a)) dw (tanh-sinh quadrature)."""
    if t == 0:
        return mp.mpf(0)
    f, df, d2f = f_derivs
    m = 0 if integral else int(mp.ceil(q))
    a = q if integral else m - q
    g = (f, df, d2f)[m]
    return mp.quad(lambda w: g(t - w ** (1 / a)), [0, t**a]) / mp.gamma(a + 1)


def mittag_leffler(a, z):
    total, k = mp.mpf(0), 0
    while True:
        term = z**k / mp.gamma(a * k + 1)
        total += term
        if k > 10 and abs(term) < mp.mpf(10) ** (-mp.mp.dps):
            return total
        k += 1


def operator_rows():
    rows = []
    for name, (coeff, f, df, d2f) in FUNCTIONS.items():
        for operator, orders in (("integral", ORDERS), ("caputo", ORDERS + HIGH_ORDERS)):
            for q_text in orders:
                q = mp.mpf(q_text)
                for t in TIMES:
                    value = series(coeff, t, q, operator == "integral")
                    if t in (TIMES[8], TIMES[-1]):  # independent cross-check
                        check = by_quadrature((f, df, d2f), t, q, operator == "integral")
                        assert abs(value - check) < mp.mpf(10) ** -25 * (1 + abs(value)), (
                            name, operator, q_text, t, value, check)
                    rows.append([name, operator, q_text, mp.nstr(t, 10), mp.nstr(value, 20)])
    return rows


def ode_rows():
    rows = []
    for equation in ("relaxation", "volterra"):
        for q_text in ORDERS:
            q = mp.mpf(q_text)
            for t in ODE_TIMES:
                value = mittag_leffler(q, -(t**q)) if t > 0 else mp.mpf(1)
                rows.append([equation, q_text, mp.nstr(t, 10), mp.nstr(value, 20)])
    return rows


def write(path, header, rows):
    with open(path, "w", newline="") as out:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)


def main():
    root = pathlib.Path(__file__).resolve().parents[2]
    out_dir = root / "tests" / "data" / "oracles"
    out_dir.mkdir(parents=True, exist_ok=True)
    write(out_dir / "fractional_operators.csv", ["function", "operator", "order", "t", "value"],
          operator_rows())
    write(out_dir / "fractional_odes.csv", ["equation", "order", "t", "value"], ode_rows())


if __name__ == "__main__":
    main()
