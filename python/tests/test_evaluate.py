"""fopid.evaluate: the tuner's objective for many candidates at once (lanes, threads)."""

import numpy as np
import pytest

import fopid
from conftest import QUICK

# (kp, ki, kd, lambda, mu) rows of different orders, the integer PID among them, one that
# diverges (row 3: D^1.9 alone): 9 rows, a full group of 8 lanes and one more.
CANDIDATES = np.array([
    [10.0, 5.0, 3.0, 0.5, 0.5],
    [20.0, 1.0, 4.0, 0.9, 0.3],
    [5.0, 0.0, 1.0, 1.0, 1.0],
    [0.0, 0.0, 300.0, 0.5, 1.9],
    [8.0, 2.0, 2.5, 0.106, 0.99],
    [15.0, 8.0, 6.0, 0.2, 0.6],
    [30.0, 3.0, 9.0, 0.7, 0.8],
    [12.0, 4.0, 5.0, 1.0, 0.5],
    [6.0, 6.0, 2.0, 0.4, 1.0],
])


@pytest.fixture(scope="module")
def lanes():
    return fopid.evaluate(str(QUICK), CANDIDATES)


def test_one_result_per_candidate_with_tunes_keys(lanes):
    assert len(lanes) == len(CANDIDATES)
    assert set(lanes[0]) == {"cost", "itae", "penalty", "torque_excess_s", "diverged",
                             "saturated_time", "peak_torque_commanded", "peak_torque_applied",
                             "metrics"}
    assert [e["diverged"] for e in lanes] == [i == 3 for i in range(len(CANDIDATES))]
    for e in lanes:
        assert np.isfinite(e["cost"]) and e["cost"] >= e["itae"] > 0


def test_lanes_agree_with_one_at_a_time_and_with_simulate(lanes):
    scalar = fopid.evaluate(str(QUICK), CANDIDATES, batch=1, threads=1)
    for i, (a, b) in enumerate(zip(lanes, scalar)):
        # A lane gives the scalar simulation's bits (docs/simulator.md, "Batched simulation").
        assert a["cost"] == b["cost"], i
        assert a["diverged"] == b["diverged"]
        if not b["diverged"]:
            # One at a time is simulate() itself: the same bits.
            assert b["itae"] == fopid.simulate(str(QUICK), CANDIDATES[i])["itae"], i


def test_threads_do_not_change_the_result(lanes):
    two = fopid.evaluate(str(QUICK), CANDIDATES, threads=2)
    assert [e["cost"] for e in two] == [e["cost"] for e in lanes]


def test_agrees_with_tune():
    best = fopid.tune(str(QUICK), pop=6, iters=2, seed=3, threads=1)
    g = best["gains"]
    x = [[g["kp"], g["ki"], g["kd"], g["lambda"], g["mu"]]]
    assert fopid.evaluate(str(QUICK), x, batch=1)[0]["cost"] == best["cost"]


def test_iopid_rows_are_three_gains():
    pid = fopid.evaluate(str(QUICK), CANDIDATES[:4, :3], iopid=True, batch=1)
    full = CANDIDATES[:4].copy()
    full[:, 3:] = 1.0
    assert [e["cost"] for e in pid] == [e["cost"] for e in
                                        fopid.evaluate(str(QUICK), full, batch=1)]


def test_bad_input_names_the_candidate():
    bad = CANDIDATES[:3].copy()
    bad[1, 3] = 1.5
    for kwargs, match in [
        (dict(candidates=bad), r"candidates\[1\]: lambda"),
        (dict(candidates=CANDIDATES[0]), r"expected shape \(n, 5\).*got \(5,\)"),
        (dict(candidates=CANDIDATES[:, :3]), r"expected shape \(n, 5\)"),
        (dict(candidates=[[1, 2, 3, float("nan"), 0.5]]), "finite"),
        (dict(candidates=CANDIDATES, penalty="huge"), "penalty: unknown 'huge'"),
        (dict(candidates=CANDIDATES, batch=3), "batch: must be"),
        (dict(candidates=CANDIDATES, threads=-1), "threads"),
        (dict(candidates=[[-1, 2, 3, 0.5, 0.5]]), r"candidates\[0\]: kp: must be >= 0"),
    ]:
        with pytest.raises(ValueError, match=match):
            fopid.evaluate(str(QUICK), **kwargs)
