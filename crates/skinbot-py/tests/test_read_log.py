"""read_log against the samples of the same run: the log's values are the run's, rounded to
f32, at the log's rate, in both encodings."""

import subprocess

import numpy as np
import pytest

import skinbot
from test_scenario import BIN, PAPER

PAIRS = {  # read_log's column: the run's sample column
    "q": "q", "qd": "qd", "tau": "tau", "x": "x", "x_d": "x_d", "xdot_d": "xdot_d",
    "e1": "e1", "phi": "phi", "f": "f",
}


@pytest.mark.parametrize("encoding", ["protobuf", "json"])
def test_the_command_lines_log_is_the_runs_samples_in_f32(tmp_path, encoding):
    log = tmp_path / f"paper-{encoding}.mcap"
    p = subprocess.run([str(BIN), "run", str(PAPER), "-o", str(log), "--log-rate", "100",
                        "--encoding", encoding], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    got = skinbot.read_log(log)
    run = skinbot.Scenario.load(PAPER).run(log_rate=100)
    s = run.samples
    assert got["controller"] == "blf-fuzzy"
    assert got["t"].shape == (2000,) and got["q"].shape == (2000, 3)
    np.testing.assert_allclose(got["t"], s["t"], rtol=0, atol=1e-12)
    for col, sample in PAIRS.items():
        want = s[sample].astype(np.float32).astype(np.float64)
        assert np.array_equal(got[col], want), col
    # the logged V1 is eq. (23) of the run's e1: Σ ½ ln(b² / (b² − e1²))
    b2 = np.asarray(run.summary["barrier"]) ** 2
    v1 = (0.5 * np.log(b2 / (b2 - s["e1"] ** 2))).sum(axis=1)
    np.testing.assert_allclose(got["v1"], v1, rtol=1e-6, atol=1e-12)


def test_a_file_that_is_not_a_log_is_refused(tmp_path):
    bad = tmp_path / "not.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"junk" * 10)
    with pytest.raises(skinbot.LogError) as e:
        skinbot.read_log(bad)
    assert str(bad) in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(skinbot.LogError):
        skinbot.read_log(tmp_path / "missing.mcap")


# ---- every channel, against an independent reader -------------------------------------------

import sys  # noqa: E402

sys.path.insert(0, str(PAPER.parents[1] / "tests" / "python"))
import check_mcap  # noqa: E402  (the repository's independent reader: mcap + protobuf packages)
from mcap.reader import make_reader  # noqa: E402

from skinbot import _log  # noqa: E402

CONTROL = {"/robot/joint_state", "/robot/cartesian", "/controller"}


def independent(path):
    """{topic: (schema, log times, messages)} of every channel but the control ones, read by the
    Python mcap package, each protobuf message decoded by Google's protobuf package from the
    schema in the file, in Foxglove's JSON conventions."""
    out, classes = {}, {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic in CONTROL:
                continue
            if schema.name not in classes:
                classes[schema.name] = check_mcap.protobuf_class(schema)
            m = check_mcap.as_dict(classes[schema.name].FromString(message.data))
            _, times, msgs = out.setdefault(channel.topic, (schema.name, [], []))
            times.append(message.log_time)
            msgs.append(m)
    return out


def same(a, b, where=""):
    """a and b are the same columns: arrays of one shape, dtype kind and values, the same keys."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.shape == b.shape and a.dtype.kind == b.dtype.kind, where
        assert np.array_equal(a, b), where
    elif isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (where, sorted(a), sorted(b))
        for k in a:
            same(a[k], b[k], f"{where}/{k}")
    else:
        assert a == b, where


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("logs")
    out = {}
    for encoding in ("protobuf", "json"):
        log = d / f"paper-{encoding}.mcap"
        p = subprocess.run([str(BIN), "run", str(PAPER), "-o", str(log), "--log-rate", "100",
                            "--encoding", encoding], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        out[encoding] = log
    return out


def test_every_channel_is_what_an_independent_reader_decodes(logs):
    got = skinbot.read_log(logs["protobuf"])
    want = independent(logs["protobuf"])
    assert set(want) == set(check_mcap.EXPECTED) - CONTROL
    for topic, (schema, times, msgs) in want.items():
        assert got[topic]["schema"] == schema
        same({k: v for k, v in got[topic].items() if k != "schema"}, _log.channel(np.array(times), msgs), topic)


def test_every_channel_reads_the_same_from_either_encoding(logs):
    pb, js = skinbot.read_log(logs["protobuf"]), skinbot.read_log(logs["json"])
    assert list(pb) == list(js)
    same(pb, js)


def test_the_channels_hold_the_run(logs):
    """What the channels say, against the run itself and the repository's URDF."""
    got = skinbot.read_log(logs["protobuf"])
    run = skinbot.Scenario.load(PAPER).run(log_rate=100).samples
    a = got["/adhesion"]
    f32 = lambda x: x.astype(np.float32).astype(np.float64)  # noqa: E731
    np.testing.assert_allclose(a["t"], run["t"], rtol=0, atol=1e-12)
    assert np.array_equal(a["margin"], f32(run["adhesion_margin"]))
    assert np.array_equal(a["normal_force"], f32(run["normal_force"]))
    assert a["force"].shape == (2000, 3) and set(a["limit"]) <= {"detach", "slip", "tip", "twist"}
    # the margin is the least of detach and shear and tip (MODEL.md section 9)
    least = np.minimum(np.minimum(a["detach"], a["shear"]), a["tip"])
    assert np.array_equal(a["margin"], least)
    urdf = (PAPER.parents[1] / "crates" / "skinbot-log" / "assets" / "skinbot.urdf").read_text()
    assert got["/robot_description"]["data"].tolist() == [urdf]
    tf = got["/tf"]["transforms"]
    for frame in tf.values():
        assert frame["translation"].shape == (len(got["/tf"]["t"]), 3)
        assert np.allclose(np.linalg.norm(frame["rotation"], axis=1), 1.0)  # unit quaternions
    assert got["/log"]["message"][0].startswith("run start: scenario paper")
    assert got["/events"]["metadata"][0]["controller"] == "blf-fuzzy"
