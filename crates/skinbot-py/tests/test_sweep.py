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
    import time

    root = PAPER.parents[1]
    seen = []

    def progress(done, total):
        # Ctrl-C once the first cases are done: an event of the sweep's, not a time
        seen.append((done, total))
        if len(seen) == 1:
            signal.raise_signal(signal.SIGINT)

    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        skinbot.sweep(root / "sweeps" / "mass-friction-mc.toml", jobs=2, progress=progress)
    # the runs under way end at their next control period: well before the sweep's 9 s
    assert time.monotonic() - t0 < 4.0
    assert len(seen) == 1 and 1 <= seen[0][0] < 500 and seen[0][1] == 500, seen


def test_progress_counts_every_case_and_its_exception_stops_the_sweep(tmp_path):
    paper = PAPER.as_posix()
    path = tmp_path / "s.toml"
    path.write_text(
        f'scenario = "{paper}"\nsamples = 8\nseed = 1\nset = ["simulation.duration_s=0.2"]\n'
        '[[parameter]]\nkey = "robot.m1"\nuniform = { low = 5.0, high = 7.0 }\n'
    )
    seen = []
    skinbot.sweep(path, jobs=2, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (8, 8), seen
    assert all(b[0] > a[0] for a, b in zip(seen, seen[1:])), seen

    class Enough(Exception):
        pass

    def stop(done, total):
        raise Enough(done, total)

    path.write_text(path.read_text().replace("samples = 8", "samples = 400"))
    with pytest.raises(Enough) as e:
        skinbot.sweep(path, jobs=1, progress=stop)
    done, total = e.value.args
    assert 1 <= done < total == 400
