#!/usr/bin/env python3
"""High-precision oracle for the closed loop of the FOPID computed-torque controller.

With a perfect model and no saturation, eq. (12) of Rezali et al. (2023) substituted into the
plant (1) leaves, per joint, the linear fractional error equation (14):

    e''(t) + kp e(t) + ki I^lam e(t) + kd D^mu e(t) = 0,   e(0) = e0, e'(0) = v0,

with I^lam the Riemann-Liouville integral and D^mu, mu in (0, 1], the Caputo derivative
(the simulator computes D^mu e = I^(1-mu) e' from the measured velocity, which is Caputo by
construction). Laplace transforms (Podlubny 1999, sec. 2.8):

    L{e''} = s^2 E - s e0 - v0,  L{I^lam e} = s^-lam E,  L{D^mu e} = s^mu E - s^(mu-1) e0,

so
    E(s) = (s e0 + v0 + kd s^(mu-1) e0) / (s^2 + kp + ki s^-lam + kd s^mu).

The Caputo initial-value term kd s^(mu-1) e0 is the only one: I^lam has none and the Caputo
derivative of order mu in (0, 1) needs only e(0). (A Riemann-Liouville D^mu would instead have
a term in (I^(1-mu) e)(0) = 0 and no e0 term, which is why it kicks at t = 0.) For mu = 1 the
term is kd e0, the integer PID's.

e(t) is obtained by numerical inverse Laplace transform (mpmath.invertlaplace, Talbot), checked
against de Hoog's method; for lam = mu = 1 (integer PID) E(s) is rational,
E(s) = (s^2 e0 + s (v0 + kd e0)) / (s^3 + kd s^2 + kp s + ki), and e(t) is also written in
closed form as the sum of residues over the roots of the cubic; the script checks that both
agree.

Writes tests/data/oracles/closed_loop.csv (repository-relative):
    case,kp,ki,kd,lambda,mu,t,e        (e0 = 1, v0 = 0; the error equation is linear, so a joint
                                        starting at e(0) = c has error c e(t))
Cases: "fopid" (Table 2: 131.1, 155, 200, 0.106, 0.99), "pid" (131.1, 155, 200, 1, 1).
Precision: mp.dps = 30; values written with 17 significant digits.
Run: python3 scripts/oracles/closed_loop_oracle.py
"""

import csv
import pathlib

import mpmath as mp

mp.mp.dps = 30

CASES = {
    "fopid": (mp.mpf("131.1"), mp.mpf("155"), mp.mpf("200"), mp.mpf("0.106"), mp.mpf("0.99")),
    "pid": (mp.mpf("131.1"), mp.mpf("155"), mp.mpf("200"), mp.mpf(1), mp.mpf(1)),
}
TIMES = [mp.mpf(k) / 8 for k in range(1, 41)]  # 0.125 .. 5 s
E0, V0 = mp.mpf(1), mp.mpf(0)


def transform(kp, ki, kd, lam, mu):
    def E(s):
        return (s * E0 + V0 + kd * s ** (mu - 1) * E0) / (s**2 + kp + ki * s ** (-lam) + kd * s**mu)
    return E


def pid_closed_form(kp, ki, kd, t):
    """Residues of (s^2 e0 + s (v0 + kd e0)) / (s^3 + kd s^2 + kp s + ki)."""
    roots = mp.polyroots([1, kd, kp, ki], maxsteps=200, extraprec=60)
    total = mp.mpc(0)
    for r in roots:
        numerator = r**2 * E0 + r * (V0 + kd * E0)
        derivative = 3 * r**2 + 2 * kd * r + kp
        total += numerator / derivative * mp.exp(r * t)
    return mp.re(total)


def main():
    root = pathlib.Path(__file__).resolve().parents[2]
    out = root / "tests" / "data" / "oracles" / "closed_loop.csv"
    rows = []
    for name, (kp, ki, kd, lam, mu) in CASES.items():
        E = transform(kp, ki, kd, lam, mu)
        for t in TIMES:
            talbot = mp.invertlaplace(E, t, method="talbot")
            hoog = mp.invertlaplace(E, t, method="dehoog")
            if abs(talbot - hoog) > mp.mpf("1e-12"):
                raise SystemExit(f"{name} t={t}: talbot {talbot} vs dehoog {hoog}")
            if name == "pid":
                exact = pid_closed_form(kp, ki, kd, t)
                if abs(exact - talbot) > mp.mpf("1e-15"):
                    raise SystemExit(f"pid t={t}: closed form {exact} vs talbot {talbot}")
                value = exact
            else:
                value = talbot
            rows.append([name, mp.nstr(kp, 17), mp.nstr(ki, 17), mp.nstr(kd, 17),
                         mp.nstr(lam, 17), mp.nstr(mu, 17), mp.nstr(t, 17), mp.nstr(value, 17)])
    with out.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["case", "kp", "ki", "kd", "lambda", "mu", "t", "e"])
        w.writerows(rows)
    print(f"wrote {out} ({len(rows)} rows)")


if __name__ == "__main__":
    main()
