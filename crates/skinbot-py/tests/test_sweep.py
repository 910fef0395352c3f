"""skinbot.sweep against `skinbot sweep`: the same results table."""

import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

import skinbot
from test_scenario import PAPER, cli

SWEEP = """scenario = "{paper}"
description = "a small grid for the Python package's test"
controllers = ["blf-fuzzy", "smc"]

[[parameter]]
key = "controller.blf.k1"
values = [5.0, 10.0]

[[parameter]]
key = "robot.m1"
values = [5.0, 7.0]
"""


def test_a_sweep_is_the_command_lines(tmp_path, monkeypatch):
    path = tmp_path / "grid.toml"
    path.write_text(SWEEP.format(paper=PAPER))
    p = cli("sweep", path, "-o", tmp_path / "out", "--jobs", "2")
    assert p.returncode == 0, p.stderr
    want = pq.read_table(tmp_path / "out" / "results.parquet")
    got = skinbot.sweep(path, jobs=2)
    assert got.num_rows == want.num_rows == 8
    assert got.column_names == want.column_names
    for name in want.column_names:
        a, b = got.column(name).to_pylist(), want.column(name).to_pylist()
        assert a == b, name
    # without pyarrow: a dict of numpy columns, the same values
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    cols = skinbot.sweep(path, jobs=1)
    assert isinstance(cols, dict) and list(cols) == want.column_names
    for name in want.column_names:
        assert isinstance(cols[name], np.ndarray)
        assert cols[name].tolist() == want.column(name).to_pylist(), name


def test_a_bad_sweep_is_the_command_lines_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(SWEEP.format(paper=PAPER).replace("values = [5.0, 7.0]", "values = [-5.0]"))
    p = cli("sweep", path, "-o", tmp_path / "out")
    assert p.returncode == 2 and not (tmp_path / "out" / "results.parquet").exists()
    with pytest.raises(skinbot.ScenarioError) as e:
        skinbot.sweep(path)
    assert str(e.value) == p.stderr.strip().removeprefix("skinbot: error: ")
    assert "robot.m1 = -5" in str(e.value)
    with pytest.raises(skinbot.ScenarioError):
        skinbot.sweep(path, jobs=0)


def test_ctrl_c_stops_a_sweep():
    import signal
    import threading
    import time

    root = PAPER.parents[1]
    timer = threading.Timer(0.5, lambda: signal.raise_signal(signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            skinbot.sweep(root / "sweeps" / "mass-friction-mc.toml", jobs=2)
    finally:
        timer.cancel()
    # the runs under way end at their next control period: well before the sweep's 9 s
    assert time.monotonic() - t0 < 4.0
