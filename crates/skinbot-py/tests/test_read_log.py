"""read_log against the samples of the same run: the log's values are the run's, rounded to
f32, at the log's rate, in both encodings."""

import subprocess

import numpy as np
import pytest

import skinbot
from test_scenario import BIN, PAPER

PAIRS = {  # read_log's column: the run's sample column
    "q": "q", "qd": "qd", "tau": "tau", "x": "x", "x_d": "x_d", "xdot_d": "x_d_dot",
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
