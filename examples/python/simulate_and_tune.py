"""A user's script on the installed fopid module: check a scenario, simulate it with its own
gains, tune the gains briefly, and simulate again with the tuned ones.

    PYTHONPATH=P/lib/python3/dist-packages /usr/bin/python3 simulate_and_tune.py SCENARIO.yaml

Exit 0 when every step ran and the tuned run did not diverge. (On a scenario whose torque limits
saturate, the tuner's cost also charges the torque beyond the limits, so the tuned ITAE alone
may be higher than the scenario's.)
"""

import sys

import fopid


def main(scenario):
    report = fopid.check(scenario)
    print(f"feasible under the torque limits: {report['feasible']}")

    before = fopid.simulate(scenario)
    print(f"scenario's gains: ITAE {before['itae']:.6g}, cost {before['cost']:.6g}, "
          f"{before['t'].size} samples of {before['q'].shape[1]} joints")

    result = fopid.tune(scenario, algorithm="gwo", pop=12, iters=10, seed=1, threads=1)
    gains = result["gains"]
    print("tuned gains:", {k: round(v, 4) for k, v in gains.items()})

    after = fopid.simulate(scenario, gains=gains)
    print(f"tuned gains: ITAE {after['itae']:.6g}, tuner's cost {result['cost']:.6g}")
    return 1 if after["diverged"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
