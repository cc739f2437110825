"""Shared fixtures of the fopid module's tests (run by CTest: see python/CMakeLists.txt)."""

import os
import pathlib
import shutil
import tempfile

import pytest
from hypothesis.configuration import set_hypothesis_home_dir

# Hypothesis caches (unicode tables) outside the source tree, not in ./.hypothesis.
set_hypothesis_home_dir(os.path.join(tempfile.gettempdir(), "fopid-python-tests-hypothesis"))

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
SCENARIOS = REPO / "scenarios"
FANUC = MODELS / "fanuc_m710ic70.urdf"
ARM7 = MODELS / "arm_7dof.urdf"
PLANAR = MODELS / "planar_2r.urdf"
QUICK = SCENARIOS / "tune_quick.yaml"


@pytest.fixture(scope="session")
def fopid_executable():
    """The `fopid` command of the same build (CTest sets FOPID_EXECUTABLE)."""
    exe = os.environ.get("FOPID_EXECUTABLE") or shutil.which("fopid")
    if not exe or not os.path.exists(exe):
        pytest.skip("the fopid executable is not known (set FOPID_EXECUTABLE)")
    return exe


def quick_dict():
    """scenarios/tune_quick.yaml as a dict (kept equal by test_dict_equals_file)."""
    return {
        "name": "tune_quick",
        "model": str(PLANAR),
        "trajectory": {"q_init": [0.0, 0.0], "q_fin": [1.0, 0.5], "duration": 1.5},
        "initial_offset": 0.05,
        "horizon": 2.0,
        "control_period": 0.001,
        "integration_step": 0.001,
        "limits": {"effort": [60, 30]},
        "gains": {"kp": 131.1, "ki": 155, "kd": 200, "lambda": 0.106, "mu": 0.99},
        "operator": {"method": "soe", "definition": "caputo", "derivative_input": "velocity"},
        "friction": {"plant": False, "compensate": False},
        "seed": 7,
        "divergence": {"error_bound": 10.0, "penalty": 1.0e6},
    }
