"""fopid.simulate and fopid.check against the `fopid` command, shapes and bad input."""

import json
import subprocess

import numpy as np
import pytest

import fopid
from conftest import QUICK, SCENARIOS, quick_dict

SERIES = ["q", "qd", "q_desired", "error", "tau_commanded", "tau_applied", "q_measured"]


@pytest.fixture(scope="module")
def quick():
    return fopid.simulate(str(QUICK))


@pytest.fixture(scope="module")
def cli_summary(fopid_executable, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    subprocess.run([fopid_executable, "simulate", str(QUICK), "--out", str(out)], check=True,
                   capture_output=True)
    return json.loads((out / "summary.json").read_text())


def test_same_metrics_as_cli(quick, cli_summary):
    assert quick["itae"] == pytest.approx(cli_summary["itae"], rel=1e-10)
    # Every metric of summary.json, under the same key (the JSON prints 12 digits).
    for key, value in cli_summary.items():
        if key in ("gains", "feasibility", "scenario"):
            continue
        assert key in quick, key
        if isinstance(value, (bool, str)):
            assert quick[key] == value, key
        else:
            np.testing.assert_allclose(quick[key], value, rtol=1e-10, atol=1e-12, err_msg=key)
    for key in ("kp", "ki", "kd", "lambda", "mu"):
        np.testing.assert_allclose(quick["gains"][key], cli_summary["gains"][key], rtol=1e-12)
    for key, value in cli_summary["feasibility"].items():
        if isinstance(value, (bool, list)) and key == "warnings":
            assert quick["feasibility"][key] == value
        elif isinstance(value, bool):
            assert quick["feasibility"][key] == value
        else:
            np.testing.assert_allclose(quick["feasibility"][key], value, rtol=1e-10, atol=1e-9)
    assert quick["scenario"]["name"] == "tune_quick"


def test_shapes(quick):
    t = quick["t"]
    samples = t.shape[0]
    assert t.ndim == 1 and samples > 100
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    for key in SERIES:
        assert quick[key].shape == (samples, 2), key
        assert quick[key].dtype == np.float64
    np.testing.assert_allclose(quick["error"], quick["q_desired"] - quick["q"], atol=1e-12)
    # Without noise the controller measured the true position.
    np.testing.assert_array_equal(quick["q_measured"], quick["q"])
    assert quick["settled"].dtype == np.bool_
    assert np.all(np.abs(quick["tau_applied"]) <= quick["torque_limit"] + 1e-12)


def test_decimation(quick):
    every = fopid.simulate(str(QUICK), decimation=1)
    assert every["steps"] == quick["steps"]
    assert every["t"].shape[0] > 5 * quick["t"].shape[0]
    assert every["itae"] == quick["itae"]
    with pytest.raises(ValueError, match="decimation"):
        fopid.simulate(str(QUICK), decimation=0)


def test_dict_equals_file(quick):
    run = fopid.simulate(quick_dict())
    assert run["itae"] == quick["itae"]
    np.testing.assert_array_equal(run["q"], quick["q"])


def test_gains(quick):
    g = quick_dict()["gains"]
    five = [g["kp"], g["ki"], g["kd"], g["lambda"], g["mu"]]
    assert fopid.simulate(str(QUICK), five)["itae"] == quick["itae"]
    assert fopid.simulate(str(QUICK), np.array(five))["itae"] == quick["itae"]
    assert fopid.simulate(str(QUICK), dict(g))["itae"] == quick["itae"]
    other = fopid.simulate(str(QUICK), {"kp": 60.0, "kd": [20.0, 25.0]})
    np.testing.assert_array_equal(other["gains"]["kp"], [60.0, 60.0])
    np.testing.assert_array_equal(other["gains"]["kd"], [20.0, 25.0])
    np.testing.assert_array_equal(other["gains"]["ki"], [155.0, 155.0])
    assert other["itae"] != quick["itae"]
    with pytest.raises(ValueError, match="unknown key 'kq'"):
        fopid.simulate(str(QUICK), {"kq": 1.0})
    with pytest.raises(ValueError, match="lambda"):
        fopid.simulate(str(QUICK), [100, 100, 10, 1.5, 0.5])
    with pytest.raises(ValueError, match=r"^gains: expected shape \(5,\)"):
        fopid.simulate(str(QUICK), [1, 2, 3])
    with pytest.raises(ValueError, match="finite"):
        fopid.simulate(str(QUICK), {"kp": float("nan")})
    with pytest.raises(ValueError, match=r"gains\['kd'\]: expected shape \(2,\)"):
        fopid.simulate(str(QUICK), {"kd": [1, 2, 3]})


def cli_error(exe, path):
    r = subprocess.run([exe, "check", str(path)], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    return [line for line in r.stderr.splitlines() if line.startswith("error: ")][0][7:]


def test_bad_yaml_same_message_as_cli(tmp_path, fopid_executable):
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\nhorizon: [1, 2\n")
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text(QUICK.read_text().replace("horizon: 2.0", "horizon: 2.0\nhorizn: 3"))
    unknown_text = unknown.read_text().replace("model: planar_2r.urdf",
                                               f"model: {SCENARIOS.parent / 'models/planar_2r.urdf'}")
    unknown.write_text(unknown_text)
    for path in (broken, unknown, tmp_path / "missing.yaml"):
        message = cli_error(fopid_executable, path)
        for fn in (fopid.simulate, fopid.check):
            with pytest.raises(ValueError) as info:
                fn(str(path))
            assert str(info.value) == message
    with pytest.raises(ValueError, match="horizn"):
        fopid.check(unknown)


def test_bad_dicts():
    d = quick_dict()
    d["horizn"] = 3
    with pytest.raises(ValueError, match="horizn"):
        fopid.simulate(d)
    d = quick_dict()
    d["horizon"] = float("nan")
    with pytest.raises(ValueError, match="horizon"):
        fopid.simulate(d)
    d = quick_dict()
    d["trajectory"]["q_fin"] = [1.0, 0.5, 0.2]
    with pytest.raises(ValueError, match="q_fin"):
        fopid.check(d)
    d = quick_dict()
    d[3] = 4
    with pytest.raises(ValueError, match="keys must be strings"):
        fopid.check(d)
    d = quick_dict()
    d["seed"] = object()
    with pytest.raises(ValueError, match="seed"):
        fopid.check(d)
    d = quick_dict()
    d["self"] = d
    with pytest.raises(ValueError, match="nested too deeply"):
        fopid.check(d)
    with pytest.raises(ValueError, match="expected a YAML file path or a dict"):
        fopid.check(42)


def test_check(fopid_executable):
    report = fopid.check(str(SCENARIOS / "paper.yaml"))
    assert report["feasible"] is False  # the paper's reference, as published (README)
    assert report["peak_torque_required"].shape == (6,)
    np.testing.assert_allclose(report["margin"],
                               report["torque_limit"] - report["peak_torque_required"])
    r = subprocess.run([fopid_executable, "check", str(SCENARIOS / "paper.yaml")],
                       capture_output=True, text=True)
    assert r.returncode == 3  # infeasible (README: exit codes)
    assert "feasible: NO" in r.stdout
    quick = fopid.check(QUICK)
    assert quick["joint_names"] == ["joint_1", "joint_2"]


def test_threads(quick):
    # The GIL is released during the run: concurrent calls from Python threads, same results.
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(4) as pool:
        runs = list(pool.map(lambda _: fopid.simulate(str(QUICK)), range(4)))
        checks = list(pool.map(lambda _: fopid.check(quick_dict()), range(4)))
    assert all(r["itae"] == quick["itae"] for r in runs)
    assert all(c["feasible"] == quick["feasibility"]["feasible"] for c in checks)


@pytest.mark.parametrize("name", ["paper.yaml", "paper_friction.yaml", "paper_nominal.yaml",
                                  "tune_quick.yaml"])
def test_every_scenario_as_dict(name):
    # Nested maps in lists (disturbances, noise), per-joint vectors, booleans: the dict written
    # out as YAML loads to the same scenario as the file.
    yaml = pytest.importorskip("yaml")
    path = SCENARIOS / name
    d = yaml.safe_load(path.read_text())
    d["model"] = str(SCENARIOS.parent / "models" / d["model"])
    from_file = fopid.check(path)
    from_dict = fopid.check(d)
    for key, value in from_file.items():
        np.testing.assert_array_equal(from_dict[key], value, err_msg=key)
    if name == "paper.yaml":  # disturbances and noise in the loop, 10 s
        a, b = fopid.simulate(path), fopid.simulate(d)
        assert a["itae"] == b["itae"] and a["scenario"]["noise"] == b["scenario"]["noise"]
        np.testing.assert_array_equal(a["q_measured"], b["q_measured"])


def test_templated_dynamics(quick):
    # As `fopid simulate --templated`: the same run on the templated algorithms (to rounding).
    run = fopid.simulate(str(QUICK), templated=True)
    assert run["scenario"]["model_dynamics"] == "templated"
    assert quick["scenario"]["model_dynamics"] == "generated"
    assert run["itae"] == pytest.approx(quick["itae"], rel=1e-9)
    report = fopid.check(str(QUICK), templated=True)
    np.testing.assert_allclose(report["peak_torque_required"],
                               quick["feasibility"]["peak_torque_required"], rtol=1e-9)
