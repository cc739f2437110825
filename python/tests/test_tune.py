"""fopid.tune: a short deterministic run, argument checks, progress and Ctrl-C."""

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import fopid
from conftest import QUICK, SCENARIOS

PAPER = SCENARIOS / "paper.yaml"

SHORT = dict(algorithm="gwo", pop=6, iters=2, seed=3, threads=1)


@pytest.fixture(scope="module")
def short():
    return fopid.tune(str(QUICK), **SHORT)


def test_short_tune(short):
    assert set(short["gains"]) == {"kp", "ki", "kd", "lambda", "mu"}
    assert np.isfinite(short["cost"]) and short["cost"] > 0
    assert short["cost"] == short["evaluation"]["cost"]
    assert short["cost"] <= short["global"]["cost"]  # never worse than the global best
    h = short["history"]
    np.testing.assert_array_equal(h["iteration"], [0, 1, 2])
    assert np.all(np.diff(h["best_cost"]) <= 0)  # the best so far never gets worse
    assert short["refinement"] is not None and not short["interrupted"]
    assert short["population"] == 6 and short["generations"] == 2 and short["threads"] == 1
    # The best gains reproduce the reported ITAE in a plain simulation.
    g = short["gains"]
    run = fopid.simulate(str(QUICK), [g["kp"], g["ki"], g["kd"], g["lambda"], g["mu"]])
    assert run["itae"] == short["itae"]  # the same scalar simulation (measured: equal bits)


def test_deterministic(short):
    again = fopid.tune(str(QUICK), **SHORT)
    assert again["gains"] == short["gains"]
    assert again["cost"] == short["cost"]
    np.testing.assert_array_equal(again["history"]["best_cost"], short["history"]["best_cost"])
    # Any thread count gives the same result (docs/tuner.md, "Determinism").
    two = fopid.tune(str(QUICK), **dict(SHORT, threads=2))
    assert two["gains"] == short["gains"] and two["cost"] == short["cost"]
    other = fopid.tune(str(QUICK), **dict(SHORT, seed=4), refine=False)
    assert other["refinement"] is None
    assert other["global"]["gains"] != short["global"]["gains"]


def test_iopid_and_baseline():
    r = fopid.tune(str(QUICK), algorithm="pso", pop=6, iters=1, threads=1, refine=False,
                   iopid=True)
    assert r["gains"]["lambda"] == 1.0 and r["gains"]["mu"] == 1.0
    assert r["algorithm"] == "pso" and r["iopid"] is True


def test_bad_arguments():
    for kwargs, match in [
        (dict(algorithm="abc"), "algorithm"),
        (dict(pop=2), "pop"),
        (dict(iters=-1), "iters"),
        (dict(seed=-1), "seed"),
        (dict(threads=-2), "threads"),
        (dict(penalty="x"), "penalty"),
        (dict(progress=3), "progress"),
    ]:
        with pytest.raises(ValueError, match=match):
            fopid.tune(str(QUICK), **kwargs)


def test_progress_and_its_errors():
    seen = []
    fopid.tune(str(QUICK), pop=6, iters=2, threads=1, refine=False,
               progress=lambda i, f, c: seen.append((i, f, c)))
    assert [s[0] for s in seen] == [0, 1, 2]

    def fail(i, f, c):
        if i == 1:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        fopid.tune(str(QUICK), pop=6, iters=1000, threads=1, refine=False, progress=fail)


def test_ctrl_c_stops_cleanly():
    # SIGINT from outside in the middle of a long run (as Ctrl-C in a terminal): the run stops
    # at the next iteration boundary and KeyboardInterrupt reaches the caller, long before the
    # 1000 iterations asked for.
    script = textwrap.dedent(f"""
        import sys, time
        import fopid
        def progress(i, f, c):
            if i == 1:
                print("running", flush=True)
        start = time.time()
        try:
            fopid.tune({str(QUICK)!r}, pop=6, iters=1000, threads=1, progress=progress)
        except KeyboardInterrupt:
            print("interrupted after", round(time.time() - start, 1), "s", flush=True)
        else:
            print("not interrupted", flush=True)
        """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        assert p.stdout.readline().strip() == "running"
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 0, err
    assert out.startswith("interrupted after"), out


def test_start_and_bounds(short):
    # start= with iters=0: the refinement alone, from the given gains (fopid tune --start
    # --iters 0); bounds= narrows the box, reported back with the coordinates on it.
    x = [short["gains"][k] for k in ("kp", "ki", "kd", "lambda", "mu")]
    r = fopid.tune(str(QUICK), iters=0, threads=1, start=x)
    assert r["start"] == x and r["notes"] == []
    assert r["refinement"]["cost_before"] == short["cost"]  # measured: equal bits
    assert r["cost"] <= short["cost"]
    box = dict(kp=(1.0, 5.0), mu=(0.2, 1.5))
    b = fopid.tune(str(QUICK), pop=6, iters=1, seed=3, threads=1, refine=False, bounds=box)
    lower, upper = b["bounds"]
    assert (lower[0], upper[0]) == (1.0, 5.0) and (lower[4], upper[4]) == (0.2, 1.5)
    assert lower[0] <= b["gains"]["kp"] <= upper[0]
    assert all(name in ("kp", "ki", "kd", "lambda", "mu") and side in ("lower", "upper")
               for name, side in b["active_bounds"])


def test_start_outside_the_box_is_projected_with_a_warning():
    with pytest.warns(UserWarning, match="outside the box; projected"):
        r = fopid.tune(str(QUICK), iters=0, threads=1, start=[500, 1, 1, 0.5, 0.5],
                       bounds=dict(kp=(0.0, 100.0)))
    assert len(r["notes"]) == 1 and "--start" in r["notes"][0]
    assert 0.0 <= r["refinement"]["x"][0] <= 100.0


def test_bad_start_and_bounds():
    for kwargs, match in [
        (dict(start=[1, 2, 3]), r"start: expected kp,ki,kd,lambda,mu \(5 numbers\), got 3"),
        (dict(start=[1, 2, 3, 4, 5], iopid=True), r"start: expected kp,ki,kd \(3 numbers\), got 5"),
        (dict(start=[1, 2, float("nan"), 0.5, 0.5]), "start: not a finite number: 'nan'"),
        (dict(start="1,2,3,0.5,0.5"), "start: expected a sequence"),
        (dict(bounds=[1, 2]), "bounds: expected a dict"),
        (dict(bounds=dict(kq=(0, 1))), "bounds: unknown gain 'kq'"),
        (dict(bounds=dict(kp=(5, 1))), "bounds: kp: lower bound must be < upper bound"),
        (dict(bounds=dict(mu=(0.1, 2.5))), r"bounds: mu: must lie in \(0, 2\)"),
        (dict(bounds=dict(lambda_=(0.1, 0.5))), "bounds: unknown gain 'lambda_'"),
        (dict(bounds=dict(kd=(1,))), r"bounds: kd: expected \(lo, hi\)"),
        (dict(bounds=dict(ki=(0, float("inf")))), "bounds: ki: bounds must be finite"),
    ]:
        with pytest.raises(ValueError, match=match):
            fopid.tune(str(QUICK), pop=6, iters=1, threads=1, **kwargs)


def test_ctrl_c_stops_the_refinement_too():
    # iters=0: the refinement alone, from the scenario's gains (paper.yaml: ~3 s uninterrupted). It
    # used to ignore Ctrl-C to its end; now the signal stops its simulations and raises. The
    # bound is relative: interrupted 0.3 s in, it must end well before the uninterrupted run.
    script = textwrap.dedent(f"""
        import os, signal, threading, time
        import fopid
        start = time.time()
        fopid.tune({str(PAPER)!r}, pop=4, iters=0, threads=1)
        alone = time.time() - start
        threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.time()
        try:
            fopid.tune({str(PAPER)!r}, pop=4, iters=0, threads=1)
        except KeyboardInterrupt:
            print("interrupted", round((time.time() - start) / alone, 2), flush=True)
        else:
            print("not interrupted", flush=True)
        """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       env=os.environ, timeout=120)
    assert p.returncode == 0, p.stderr
    words = p.stdout.split()
    assert words[0] == "interrupted", p.stdout
    assert float(words[1]) < 0.6, p.stdout
