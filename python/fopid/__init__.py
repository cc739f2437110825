"""fopid: closed-form robot dynamics and fractional-order PID computed-torque control.

The compiled extension ``fopid._fopid`` does the work; this package re-exports it.

    import fopid
    robot = fopid.Model("models/fanuc_m710ic70.urdf")
    M = robot.mass_matrix([0, 0.3, -0.2, 0, 0.5, 0])   # (6, 6), kg·m²
    run = fopid.simulate("scenarios/tune_quick.yaml")  # time series + summary.json metrics
    best = fopid.tune("scenarios/tune_quick.yaml", pop=10, iters=5)
    costs = [e["cost"] for e in fopid.evaluate("scenarios/tune_quick.yaml", candidates)]

See docs/python.md for the whole API.
"""

from ._fopid import Model, check, compiled_models, evaluate, simulate, tune

__all__ = ["Model", "check", "compiled_models", "evaluate", "simulate", "tune"]
