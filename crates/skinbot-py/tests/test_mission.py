"""Missions (walks on a fuselage) and Python controllers, run and logged from Python: the
command line's summary and log, read back."""

import json

import numpy as np

import skinbot
from test_scenario import BIN, PAPER, cli

WALK = PAPER.parent / "fuselage-walk.toml"


def test_a_walk_is_the_command_lines(tmp_path):
    out = tmp_path / "walk.json"
    p = cli("run", WALK, "--no-log", "--summary", out)
    assert p.returncode == 0, p.stderr
    s = skinbot.Scenario.load(WALK)
    r = s.run(log=tmp_path / "walk.mcap", log_rate=100)
    assert r.summary == json.loads(out.read_text())
    assert r.summary["completed"] and r.summary["steps"] == r.summary["phases_planned"]
    got = r.samples
    n = len(got["t"])
    # mission time: every 10 ms of the walk's duration, phase by phase
    assert n == round(r.summary["elapsed_s"] * 100)
    assert np.all(np.diff(got["t"]) > 0)
    assert got["foot"].shape == (n, 3) and got["phase"].max() == r.summary["steps"] - 1
    # the summary's clearance is the least over the travel segments (at every period, so at
    # most the logged samples' least)
    travel = got["segment"] == "travel"
    assert set(got["segment"]) == {"lift", "travel", "lower", "settle"}
    assert r.summary["clearance_min"] <= got["clearance"][travel].min() < r.summary["clearance_min"] + 1e-4
    assert abs(np.abs(got["e1"]).max() - r.summary["error_max_abs_m"]) < 1e-3
    # the log holds the walk: its phases, one /gait/phase row a phase, as the summary's
    log = skinbot.read_log(r.log)
    assert np.array_equal(log["t"], np.round(got["t"] * 1e9) * 1e-9)
    assert np.array_equal(log["e1"], got["e1"].astype(np.float32).astype(np.float64))
    phases = log["/gait/phase"]
    assert phases["phase"].tolist() == list(range(r.summary["steps"]))
    np.testing.assert_allclose(phases["step_length"], [p["step_length_m"] for p in r.summary["phases"]], atol=5e-4)
    assert set(log["/gait"]["mover"]) == {"inner", "outer"}


def test_a_python_controllers_run_is_logged(tmp_path):
    s = skinbot.Scenario.load(PAPER)
    ref = s.run(log_rate=100)
    k = iter(range(20_000))
    full = s.run().samples["tau"]
    r = s.run(log=tmp_path / "py.mcap", log_rate=100, controller=lambda t, q, qd, x: full[next(k)])
    assert r.log == str(tmp_path / "py.mcap")
    assert r.summary == dict(ref.summary, controller="python")
    log = skinbot.read_log(r.log)
    for col in ("q", "tau", "e1"):
        assert np.array_equal(log[col], ref.samples[col].astype(np.float32).astype(np.float64)), col
    assert log["/log"]["message"][0].startswith("run start: scenario paper")
    assert "controller python" in log["/log"]["message"][0]
    assert log["/events"]["metadata"][-1]["controller"] == "python"
    # a controller that raises: the exception, and a finished log up to there
    def bad(t, q, qd, x):
        if t >= 1.0:
            raise ZeroDivisionError("boom")
        return full[int(round(t * 1000))]
    try:
        s.run(log=tmp_path / "bad.mcap", log_rate=100, controller=bad)
    except ZeroDivisionError:
        pass
    else:
        raise AssertionError("the controller's exception was not raised")
    cut = skinbot.read_log(tmp_path / "bad.mcap")
    assert len(cut["t"]) == 100 and not list(tmp_path.glob("*.tmp*"))
