"""examples/python run, and do what their docstrings say."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "python"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_pd_controller_tracks_the_paper_reference():
    pd = load("pd_controller")
    # its Jacobian is MODEL.md's: against central differences of the forward kinematics
    q = np.array([0.7, 1.6, 0.3])
    fk = lambda q: q[1] * np.array([np.cos(q[2]) * np.cos(q[0]), np.cos(q[2]) * np.sin(q[0]), np.sin(q[2])])  # noqa: E731
    h = 1e-6
    num = np.stack([(fk(q + h * e) - fk(q - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(pd.jacobian(q), num, atol=1e-8)
    r = pd.main([])
    assert r.summary["completed"] and r.summary["controller"] == "python"
    assert np.abs(r.samples["e1"]).max() < 0.005


def test_the_residual_policy_example_runs():
    p = subprocess.run([sys.executable, str(EXAMPLES / "residual_policy.py"), "1", "0.2"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 2 and all("return" in l for l in lines)


def test_the_plot_example_draws_its_figure(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "e.png"
    p = subprocess.run([sys.executable, str(EXAMPLES / "paper_plot.py"), str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
