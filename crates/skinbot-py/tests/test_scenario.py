"""The Python package against the command line it wraps: the same summary, the same messages,
the same override rules, and samples that agree with each other and with the log."""

import json
import os
import signal
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import skinbot

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "scenarios" / "paper.toml"
BIN = Path(os.environ.get("SKINBOT_BIN", ROOT / "target" / "release" / "skinbot"))


def cli(*args, cwd=None):
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def cli_summary(tmp_path, scenario, *sets):
    out = tmp_path / "summary.json"
    args = ["run", scenario, "--no-log", "--summary", out]
    for s in sets:
        args += ["--set", s]
    p = cli(*args)
    assert p.returncode == 0, p.stderr
    return json.loads(out.read_text())


def test_a_run_summary_is_the_command_lines(tmp_path):
    r = skinbot.Scenario.load(PAPER).run()
    assert r.summary == cli_summary(tmp_path, PAPER)
    assert r.summary["completed"] and r.summary["periods"] == 20_000


def test_overrides_are_set_overrides(tmp_path):
    s = skinbot.Scenario.load(PAPER, overrides={"robot.m1": 7.5, "controller.kind": "smc"})
    assert s.controller == "smc"
    want = cli_summary(tmp_path, PAPER, "robot.m1=7.5", "controller.kind=smc")
    assert s.run().summary == want
    # a string is read as --set reads its text: TOML when it is TOML
    a = skinbot.Scenario.load(PAPER, overrides={"initial.position_offset": "[0.002, 0, 0]"})
    b = skinbot.Scenario.load(PAPER, overrides={"initial.position_offset": [0.002, 0, 0]})
    assert a.run().summary == b.run().summary


def test_a_bad_scenario_raises_the_command_lines_message(tmp_path):
    for bad in sorted((ROOT / "tests" / "bad_scenarios").glob("*.toml"))[:12]:
        p = cli("run", bad, "--no-log")
        assert p.returncode == 2, (bad, p.stderr)
        want = p.stderr.strip().removeprefix("skinbot: error: ")
        with pytest.raises(skinbot.ScenarioError) as e:
            skinbot.Scenario.load(bad).run()
        assert str(e.value) == want
        assert isinstance(e.value, ValueError)
        assert "\n" not in str(e.value)


def test_a_bad_override_names_the_key_and_value():
    with pytest.raises(skinbot.ScenarioError) as e:
        skinbot.Scenario.load(PAPER, overrides={"robot.m1": -1.0})
    p = cli("run", PAPER, "--no-log", "--set", "robot.m1=-1.0")
    assert str(e.value) == p.stderr.strip().removeprefix("skinbot: error: ")
    with pytest.raises(TypeError):
        skinbot.Scenario.load(PAPER, overrides={"robot.m1": object()})
    with pytest.raises(skinbot.ScenarioError):
        skinbot.Scenario.load(PAPER, overrides={"robot..m1": 1.0})
    with pytest.raises(skinbot.ScenarioError, match="no '='"):
        skinbot.Scenario.load(PAPER, overrides={"robot.m1=7": 1.0})


def test_from_toml_is_load():
    text = PAPER.read_text()
    a = skinbot.Scenario.from_toml(text, name="paper.toml").run(log_rate=100)
    b = skinbot.Scenario.load(PAPER).run(log_rate=100)
    assert a.summary == b.summary
    with pytest.raises(skinbot.ScenarioError) as e:
        skinbot.Scenario.from_toml("[robot]\nm1 = 'x'\n", name="mine.toml")
    assert str(e.value).startswith("mine.toml")


def test_samples_are_the_runs():
    r = skinbot.Scenario.load(PAPER).run()
    s = r.samples
    n = r.summary["periods"]
    assert s["t"].shape == (n,) and s["q"].shape == (n, 3) and s["normal_force"].shape == (n,)
    assert all(a.dtype == np.float64 for a in s.values())
    np.testing.assert_allclose(s["t"], np.arange(n) * 1e-3, rtol=0, atol=1e-12)
    # the summary's numbers from the samples
    assert s["e1"].min(axis=0).tolist() == r.summary["error_min"]
    assert s["e1"].max(axis=0).tolist() == r.summary["error_max"]
    np.testing.assert_allclose(np.sqrt((s["e1"] ** 2).mean(axis=0)), r.summary["error_rms"], rtol=1e-12)
    assert s["adhesion_margin"].min() == r.summary["adhesion_margin_min"]
    # e1 = x − x_d, and x is the forward kinematics of q (MODEL.md eq. 8, k = 1)
    np.testing.assert_allclose(s["e1"], s["x"] - s["x_d"], rtol=0, atol=1e-15)
    q = s["q"]
    fk = np.stack([q[:, 1] * np.cos(q[:, 2]) * np.cos(q[:, 0]),
                   q[:, 1] * np.cos(q[:, 2]) * np.sin(q[:, 0]),
                   q[:, 1] * np.sin(q[:, 2])], axis=1)
    np.testing.assert_allclose(s["x"], fk, rtol=0, atol=1e-14)
    # fresh arrays: changing one changes nothing else
    s["q"][:] = 0
    assert not np.all(skinbot.Scenario.load(PAPER).run(log_rate=10).samples["q"] == 0)


def test_a_log_rate_decimates_and_a_bad_one_is_refused(tmp_path):
    r = skinbot.Scenario.load(PAPER).run(log=tmp_path / "p.mcap", log_rate=100)
    assert r.samples["t"].shape == (2000,) and Path(r.log).is_file()
    with pytest.raises(skinbot.ScenarioError) as e:
        skinbot.Scenario.load(PAPER).run(log_rate=7)
    p = cli("run", PAPER, "-o", tmp_path / "q.mcap", "--log-rate", "7")
    assert p.returncode == 2 and not (tmp_path / "q.mcap").exists()
    assert str(e.value) == p.stderr.strip().removeprefix("skinbot: error: ")


def test_ctrl_c_stops_a_long_run_with_keyboard_interrupt(tmp_path):
    s = skinbot.Scenario.load(PAPER, overrides={"simulation.duration_s": 3600.0})
    stop = threading.Event()

    def ctrl_c_once_the_log_grows():
        # an event, not a time: the run's log (its temporary file) is past 64 KiB
        while not stop.is_set():
            if any(p.stat().st_size > 64 * 1024 for p in tmp_path.glob(".*.partial")):
                signal.raise_signal(signal.SIGINT)
                return
            stop.wait(0.005)

    watcher = threading.Thread(target=ctrl_c_once_the_log_grows)
    watcher.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            s.run(log=tmp_path / "long.mcap", log_rate=100)
    finally:
        stop.set()
        watcher.join()
    # the log of what ran is finished, whole (an independent reader reads it to its end), and
    # no temporary file is left
    assert [p.name for p in tmp_path.iterdir()] == ["long.mcap"]
    import mcap.reader

    with open(tmp_path / "long.mcap", "rb") as f:
        times = [m.log_time for _, _, m in mcap.reader.make_reader(f).iter_messages(topics=["/controller"])]
    assert 0 < len(times) < 360_000 and times == sorted(times)


def test_the_gil_is_released_during_a_run():
    # a Python thread keeps counting while the run goes on in another
    s = skinbot.Scenario.load(PAPER)
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    before = ticks[0]
    s.run()
    during = ticks[0] - before
    stop.set()
    t.join()
    assert during > 1000, during


def test_a_python_controller_replaying_the_runs_torques_is_the_run():
    """The built-in run's torques, replayed by a Python controller period by period, give the
    same run: the controller sees each period's t, q, q̇ and reference, and its torque drives
    that period, with the plant and RK4 in Rust."""
    s = skinbot.Scenario.load(PAPER)
    ref = s.run()
    seen = []

    def replay(t, q, qd, reference):
        k = len(seen)
        seen.append(k)
        assert t == ref.samples["t"][k]
        assert np.array_equal(q, ref.samples["q"][k]) and np.array_equal(qd, ref.samples["qd"][k])
        assert np.array_equal(reference[0], ref.samples["x_d"][k])
        assert np.array_equal(reference[1], ref.samples["xdot_d"][k])
        return ref.samples["tau"][k]

    got = s.run(controller=replay)
    assert len(seen) == 20_000
    # the column's old name is the same array
    assert ref.samples["x_d_dot"] is ref.samples["xdot_d"]
    want = dict(ref.summary, controller="python")
    assert got.summary == want
    assert np.array_equal(got.samples["e1"], ref.samples["e1"])


def test_a_python_controller_that_fails_stops_the_run():
    s = skinbot.Scenario.load(PAPER)

    class Boom(Exception):
        pass

    def bad(t, q, qd, reference):
        if t >= 0.01:
            raise Boom()
        return [0.0, 0.0, 0.0]

    with pytest.raises(Boom):
        s.run(controller=bad)
    with pytest.raises(ValueError, match="three numbers"):
        s.run(controller=lambda t, q, qd, r: [1.0, 2.0])
    with pytest.raises(TypeError):
        s.run(controller=42)
    # zero torque: the inner frame falls out of the barrier, a fault in the summary
    r = s.run(controller=lambda t, q, qd, r: (0.0, 0.0, 0.0))
    assert not r.summary["completed"] and r.summary["faults"][0]["kind"] == "barrier_reached"


def test_compare_runs_both_controllers_as_the_command_line(tmp_path):
    s = skinbot.Scenario.load(PAPER)
    both = skinbot.compare(s, log_dir=tmp_path, log_rate=100)
    assert set(both) == {"blf-fuzzy", "smc"}
    assert both["blf-fuzzy"].summary == cli_summary(tmp_path, PAPER)
    assert both["smc"].summary == cli_summary(tmp_path, PAPER, "controller.kind=smc")
    assert (tmp_path / "paper-smc.mcap").is_file() and both["smc"].log.endswith("paper-smc.mcap")
    # Table 1 as `skinbot compare` prints it (5 decimals), from the results
    p = cli("compare", PAPER, "--no-log")
    assert p.returncode == 0, p.stderr
    x1 = next(l for l in p.stdout.splitlines() if l.strip().startswith("x1"))
    smc, blf = both["smc"].summary, both["blf-fuzzy"].summary
    for summary in (smc, blf):
        assert f"({summary['error_min'][0]:.5f}, {summary['error_max'][0]:.5f})" in x1


@pytest.mark.parametrize("args", [
    {"q": [0.785, 1.7, 0.6], "qd": [0.1, 0.0, -0.2]},
    {"q": [0.7, 1.5, 0.2], "qd": [0.3, -0.1, 0.05], "qdd": [1.0, 2.0, 3.0], "gravity": "exact", "alpha_deg": 120.0},
    {"q": [-2.0, 0.4, -0.9], "robot": PAPER},
])
def test_inspect_is_inspect_json(args):
    flags = ["inspect", "--json"]
    for k in ("q", "qd", "qdd"):
        if k in args:
            flags += [f"--{k}", ",".join(repr(x) for x in args[k])]
    if "gravity" in args:
        flags += ["--gravity", args["gravity"]]
    if "alpha_deg" in args:
        flags += ["--alpha-deg", repr(args["alpha_deg"])]
    if "robot" in args:
        flags += ["--robot", str(args["robot"])]
    p = cli(*flags)
    assert p.returncode == 0, p.stderr
    want = json.loads(p.stdout)
    got = skinbot.inspect(**args)

    def same(a, b):
        if isinstance(b, dict):
            assert set(a) == set(b)
            for k in b:
                same(a[k], b[k])
        elif isinstance(b, list):
            assert isinstance(a, np.ndarray) and a.dtype == np.float64
            assert np.array_equal(a, np.array(b)), (a, b)
        else:
            assert a == b

    same(got, want)


def test_inspect_outside_the_guards_is_the_command_lines_error():
    with pytest.raises(skinbot.ScenarioError) as e:
        skinbot.inspect([0.3, 1.0, 1.2])
    p = cli("inspect", "--q", "0.3,1.0,1.2")
    assert p.returncode == 2 and str(e.value) == p.stderr.strip().removeprefix("skinbot: error: ")
