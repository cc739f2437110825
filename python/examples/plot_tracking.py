"""Simulate a scenario with its own gains and with tuned ones, and plot the tracking.

    /usr/bin/python3 python/examples/plot_tracking.py [--scenario S.yaml] [--out tracking.png]

Needs the module on the path (PYTHONPATH=build/python, or an installed fopid). This is the
worked example of docs/python.md; python/tests/test_example.py runs it.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402

import fopid  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(REPO / "scenarios" / "tune_quick.yaml"))
    parser.add_argument("--out", default="tracking.png")
    args = parser.parse_args()

    # The scenario's own gains, then a short GWO + Ceres tuning from them.
    base = fopid.simulate(args.scenario)
    best = fopid.tune(args.scenario, pop=8, iters=3, seed=1, threads=1)
    g = best["gains"]
    tuned = fopid.simulate(args.scenario, g)
    print(f"scenario gains: ITAE {base['itae']:.5g}")
    print("tuned gains:    ITAE {:.5g}  (kp {kp:.4g}, ki {ki:.4g}, kd {kd:.4g}, "
          "lambda {lambda:.3g}, mu {mu:.3g})".format(tuned["itae"], **g))

    names = base["joint_names"]
    fig, axes = plt.subplots(3, len(names), figsize=(5 * len(names), 9), sharex=True,
                             squeeze=False)
    for j, name in enumerate(names):
        ax = axes[0, j]
        ax.plot(base["t"], base["q_desired"][:, j], "k--", label="reference")
        ax.plot(base["t"], base["q"][:, j], label="scenario gains")
        ax.plot(tuned["t"], tuned["q"][:, j], label="tuned")
        ax.set_title(name)
        ax.set_ylabel("q [rad]")
        ax.legend()
        ax = axes[1, j]
        ax.plot(base["t"], base["error"][:, j], label="scenario gains")
        ax.plot(tuned["t"], tuned["error"][:, j], label="tuned")
        ax.set_ylabel("e [rad]")
        ax = axes[2, j]
        limit = base["torque_limit"][j]
        ax.plot(base["t"], base["tau_applied"][:, j], label="scenario gains")
        ax.plot(tuned["t"], tuned["tau_applied"][:, j], label="tuned")
        ax.axhline(limit, color="r", lw=0.8)
        ax.axhline(-limit, color="r", lw=0.8)
        ax.set_ylabel("τ applied [N·m]")
        ax.set_xlabel("t [s]")
    fig.suptitle(f"{base['scenario']['name']}: ITAE {base['itae']:.4g} -> {tuned['itae']:.4g}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
