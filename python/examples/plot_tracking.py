"""Simulate a scenario with its own gains and with tuned ones, and plot the tracking.

    /usr/bin/python3 python/examples/plot_tracking.py [--scenario S.yaml] [--out tracking.png]

Without --scenario it runs the dict SCENARIO below (the planar 2R arm).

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

# scenarios/tune_quick.yaml (the planar 2R arm, 2 s) as a dict, with torque limits the
# reference can be followed under (the file's are low on purpose, to test saturation).
SCENARIO = {
    "name": "planar_2r_feasible",
    "model": str(REPO / "models" / "planar_2r.urdf"),
    "trajectory": {"q_init": [0.0, 0.0], "q_fin": [1.0, 0.5], "duration": 1.5},
    "initial_offset": 0.05,  # rad, q(0) − q_d(0)
    "horizon": 2.0,  # s
    "limits": {"effort": [150.0, 60.0]},  # N·m
    "gains": {"kp": 131.1, "ki": 155.0, "kd": 200.0, "lambda": 0.106, "mu": 0.99},
    "friction": {"plant": False, "compensate": False},
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", help="scenario YAML (default: the dict above)")
    parser.add_argument("--out", default="tracking.png")
    args = parser.parse_args()
    scenario = args.scenario or SCENARIO

    feasibility = fopid.check(scenario)
    print("feasible:", feasibility["feasible"], " peak torque needed [N·m]:",
          feasibility["peak_torque_required"].round(1))
    # The scenario's own gains, then a short GWO + refinement tuning.
    base = fopid.simulate(scenario)
    best = fopid.tune(scenario, pop=8, iters=3, seed=1, threads=1)
    g = best["gains"]
    tuned = fopid.simulate(scenario, g)
    # The tuner minimises J = ITAE + a penalty on the torque commanded beyond the limits, so
    # the tuned run may trade some ITAE for less saturation.
    for label, run in (("scenario gains", base), ("tuned gains   ", tuned)):
        print(f"{label}: ITAE {run['itae']:.5g}, saturated {run['saturated_time'].sum():.3g} s, "
              f"torque excess {run['torque_excess'].sum():.3g} s")
    print("tuned: kp {kp:.4g}, ki {ki:.4g}, kd {kd:.4g}, lambda {lambda:.3g}, mu {mu:.3g}; "
          "J {0:.5g}".format(best["cost"], **g))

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
    fig.suptitle(f"{base['scenario']['name']}: scenario gains (ITAE {base['itae']:.4g}) and "
                 f"tuned (ITAE {tuned['itae']:.4g}, J {best['cost']:.4g})")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
