"""docs/python.md's worked example (python/examples/plot_tracking.py) runs and writes a PNG."""

import os
import pathlib
import subprocess
import sys

import fopid
from conftest import REPO

EXAMPLE = REPO / "python" / "examples" / "plot_tracking.py"


def test_plot_tracking(tmp_path):
    out = tmp_path / "tracking.png"
    # The same fopid as this test's, whatever the working directory.
    package_parent = str(pathlib.Path(fopid.__file__).resolve().parents[1])
    path = os.pathsep.join(p for p in (package_parent, os.environ.get("PYTHONPATH")) if p)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=path)
    r = subprocess.run([sys.executable, str(EXAMPLE), "--out", str(out)], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert pathlib.Path(out).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "ITAE" in r.stdout
