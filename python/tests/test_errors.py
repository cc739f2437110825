"""Bad input found by using the module as a user would: each raises as the `fopid` command
refuses it, never crashes or blocks (tests/fuzz_regression/test_review_findings.cpp has the
C++ side)."""

import os

import pytest

import fopid
from conftest import PLANAR, QUICK, quick_dict


def test_negative_gains_are_refused_as_the_cli_refuses_them():
    # fopid simulate --gains -1,... says "--gains: kp: must be >= 0, got -1"; simulate() ran.
    with pytest.raises(ValueError, match=r"^gains: kp: must be >= 0, got -1$"):
        fopid.simulate(str(QUICK), [-1, 2, 3, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"^gains: kd\[1\]: must be >= 0, got -3$"):
        fopid.simulate(str(QUICK), {"kd": [1.0, -3.0]})
    with pytest.raises(ValueError, match=r"^gains: lambda: must be in \(0, 1\], got 1.5$"):
        fopid.simulate(str(QUICK), [1, 2, 3, 1.5, 0.5])


def test_a_fifo_as_scenario_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="is not a regular file"):
        fopid.simulate(str(fifo))
    with pytest.raises(ValueError, match="is a directory, not a file"):
        fopid.check(str(tmp_path))


def test_a_nul_in_a_file_name_is_refused():
    with pytest.raises(ValueError, match="cannot contain a NUL character"):
        fopid.simulate("abc\x00.yaml")
    with pytest.raises(ValueError, match="cannot contain a NUL character"):
        fopid.Model(str(PLANAR) + "\x00x")
    scenario = quick_dict()
    scenario["model"] = str(PLANAR) + "\x00x"
    with pytest.raises(ValueError, match=r"scenario\.model: contains a NUL character"):
        fopid.simulate(scenario)


def test_a_model_never_initialised_raises_instead_of_crashing():
    bare = fopid.Model.__new__(fopid.Model)
    with pytest.raises(TypeError, match="not initialised"):
        bare.dof
    with pytest.raises(TypeError, match="not initialised"):
        bare.mass_matrix([0.0, 0.0])


def test_a_model_in_the_shipped_folder_is_found_from_any_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scenario = quick_dict()
    scenario["model"] = "planar_2r.urdf"
    assert fopid.check(scenario)["feasible"] in (True, False)


def test_refinement_and_global_have_the_keys_of_result_json():
    r = fopid.tune(str(QUICK), pop=4, iters=1, threads=1)
    for key in ("method", "start", "start_requested", "start_projected", "report", "gains",
                "cost_before", "cost_after", "simulations"):
        assert key in r["refinement"], key
    assert r["refinement"]["method"] == "bobyqa"
    assert r["global"]["seed"] == 1


def test_threads_out_of_range_says_the_range():
    with pytest.raises(ValueError, match=r"threads: must be in \[0, 4096\]"):
        fopid.tune(str(QUICK), pop=4, iters=1, threads=5000)
