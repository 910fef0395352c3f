"""skinbot from Python: the aircraft skin inspection robot's model, controllers and simulator.

    import skinbot
    s = skinbot.Scenario.load("scenarios/paper.toml", overrides={"robot.m1": 7.5})
    r = s.run()
    print(r.summary["error_max"], r.samples["e1"].shape)   # the summary of `run --summary`

A refused scenario, override or option raises :class:`ScenarioError` (a ``ValueError``) with
the command line's one-line message. A run releases the GIL and stops on Ctrl-C with
``KeyboardInterrupt``. A bug inside the native module raises :class:`InternalError`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from ._skinbot import InternalError, LogError, NativeScenario, ScenarioError
from ._skinbot import compare as _compare
from ._skinbot import inspect as _inspect
from ._skinbot import read_log as _read_log
from ._skinbot import sweep as _sweep
from . import _log

__all__ = ["Scenario", "RunResult", "ScenarioError", "InternalError", "LogError", "compare", "inspect", "read_log", "sweep"]


def sweep(path: str | os.PathLike[str], jobs: int | None = None, progress=None):
    """``skinbot sweep``: the sweep file at ``path`` run on ``jobs`` threads (default: one a
    core), the GIL released and Ctrl-C stopping it. Returns its results table (the columns of
    ``results.parquet``, docs/sweep.md): a ``pyarrow.Table`` when pyarrow is installed, else a
    dict of numpy columns (str columns as arrays of str).

    ``progress``, a callable ``(done, total)``, is called on the calling thread whenever cases
    have finished since its last call (at most every 50 ms), as for a progress bar; an
    exception it raises stops the sweep and is raised here."""
    cols = _sweep(os.fspath(path), jobs, progress)
    try:
        import pyarrow
    except ImportError:
        return {k: (np.array(v, dtype=str) if isinstance(v, list) else v) for k, v in cols.items()}
    return pyarrow.table({k: (pyarrow.array(v, type=pyarrow.string()) if isinstance(v, list) else v)
                          for k, v in cols.items()})


def _arrays(v):
    if isinstance(v, dict):
        return {k: _arrays(x) for k, x in v.items()}
    if isinstance(v, list):
        return np.array(v, dtype=np.float64)
    return v


def inspect(q, qd=None, qdd=None, alpha_deg: float | None = None, gravity: str | None = None,
            robot: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """``skinbot inspect --json``: the model of MODEL.md sections 2-4 and the adhesion monitor
    at one state (q, q̇ = 0 and q̈ = 0 unless given), the same keys and numbers, with vectors
    and matrices as numpy arrays (3,) and (3, 3). ``alpha_deg`` and ``gravity`` ("paper" or
    "exact") default to the robot's (the paper's: 30°, "paper"); ``robot`` is a scenario file
    whose ``[robot]`` and ``[adhesion]`` to use. A state outside the guards raises
    :class:`ScenarioError` with the command line's message."""
    v = lambda x: None if x is None else [float(y) for y in np.asarray(x, dtype=np.float64).reshape(3)]  # noqa: E731
    text = _inspect(v(q), v(qd), v(qdd), None if alpha_deg is None else float(alpha_deg), gravity,
                    None if robot is None else os.fspath(robot))
    return _arrays(json.loads(text))


def compare(scenario: "Scenario", log_dir: str | os.PathLike[str] | None = None, log_rate: int | None = None) -> dict[str, "RunResult"]:
    """``skinbot compare``: the scenario run by both built-in controllers, ``{"blf-fuzzy": ...,
    "smc": ...}``, each result as :meth:`Scenario.run`'s (Table 1 is their ``error_min`` and
    ``error_max``). With ``log_dir``, each run's log is written there as ``compare`` names it,
    ``<scenario>-<controller>.mcap``."""
    runs = _compare(scenario._native, None if log_dir is None else os.fspath(log_dir), log_rate)
    return {kind: _result(*run) for kind, run in runs.items()}


def read_log(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Every channel of a skinbot MCAP log (protobuf or JSON: the same values from either),
    read by skinbot's own reader. The control samples, one row a sample: ``t`` (s), the
    (n, 3) float64 columns ``q``, ``qd``, ``tau`` (/robot/joint_state), ``x``, ``xdot``,
    ``x_d``, ``xdot_d``, ``e1``, ``e2`` (/robot/cartesian), ``fx``, ``barrier``, ``phi``,
    ``damping``, ``switching``, ``f`` (the true f of Fig. 7), ``alpha_virtual`` (/controller),
    the (n,) columns ``v1``, ``theta_norm``, ``slope_deg``, and ``controller``, its name; the
    values are the log's f32s, exactly. Every other channel is under its topic
    (``"/adhesion"``, ``"/tf"``, ``"/joint_states"``, ``"/scene"``, ``"/log"``, ``"/events"``,
    ``"/robot_description"``, a walk's ``"/gait"`` and ``"/gait/phase"``, ...): a dict with
    ``t``, each message's log time (s), and its fields as columns (``r["/adhesion"]["margin"]``,
    ``r["/tf"]["transforms"]["tcp"]["translation"]``; the rules are in ``skinbot._log``), and
    ``schema``, its type. docs/log.md lists every channel and field. A file that is not a
    readable skinbot log raises :class:`LogError` (a ``ValueError``)."""
    out = dict(_read_log(os.fspath(path)))
    for topic, schema, times, text in out.pop("channels"):
        out[topic] = dict(_log.channel(times, json.loads(text)), schema=schema)
    return out


@dataclass(frozen=True)
class RunResult:
    """A run: ``summary`` is the dict ``skinbot run --summary`` writes (the same keys and
    values); ``samples`` maps each column to a new numpy float64 array, one row a logged
    control period: ``t`` (n,), ``q``, ``qd``, ``x``, ``x_d``, ``xdot_d``, ``e1``, ``tau``,
    ``phi``, ``f`` (n, 3) and ``adhesion_margin``, ``normal_force`` (n,); a walk's (a mission's)
    add ``phase`` (n,), ``foot`` (n, 3), the moving foot in the world frame, ``clearance`` (n,)
    and ``segment`` (str: lift, travel, lower or settle), with ``t`` in mission time and the
    plane's columns in the holder's plane frame. ``log`` is the MCAP file written, if any.
    ``x_d_dot`` is the old name of ``xdot_d`` (the same array), kept for code that used it."""

    summary: dict[str, Any]
    samples: dict[str, np.ndarray]
    log: str | None


class Scenario:
    """A scenario of ``skinbot run``, read and validated by skinbot's own rules."""

    __slots__ = ("_native",)

    def __init__(self, native: NativeScenario) -> None:
        self._native = native

    @classmethod
    def load(cls, path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None) -> "Scenario":
        """Reads the TOML file at ``path``; ``overrides`` maps ``--set`` keys to values
        (``{"robot.m1": 7.5, "controller.kind": "smc"}``)."""
        return cls(NativeScenario.load(os.fspath(path), dict(overrides or {})))

    @classmethod
    def from_toml(cls, text: str, overrides: Mapping[str, Any] | None = None, name: str = "<string>") -> "Scenario":
        """Reads a scenario from its TOML text; ``name`` stands for the file in messages."""
        return cls(NativeScenario.from_toml(text, dict(overrides or {}), name))

    @classmethod
    def paper(cls, overrides: Mapping[str, Any] | None = None) -> "Scenario":
        """The paper's scenario (``scenarios/paper.toml``), built into the package."""
        return cls(NativeScenario.paper(dict(overrides or {})))

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def controller(self) -> str:
        """The controller the scenario runs: ``"blf-fuzzy"`` or ``"smc"``."""
        return self._native.controller

    @property
    def duration_s(self) -> float:
        return self._native.duration_s

    def run(
        self,
        log: str | os.PathLike[str] | None = None,
        log_rate: int | None = None,
        controller: Callable[[float, np.ndarray, np.ndarray, tuple], Any] | None = None,
    ) -> RunResult:
        """Runs the scenario as ``skinbot run`` does; ``log`` writes its MCAP log there, at
        ``log_rate`` Hz (a divisor of the control rate; default: ``run``'s). ``controller``, a
        callable ``(t, q, qd, (x_d, xdot_d, xddot_d)) -> tau``, gives the joint torque (N·m) of
        every control period in place of the scenario's controller, while the plant and RK4
        stay in Rust; the scenario's controller still computes the tracking errors, and its
        faults (the BLF-fuzzy barrier) still end the run. The summary's (and the log's)
        ``controller`` is then ``"python"``; an exception the callable raises stops the run and
        is raised, its log finished up to there. A mission's scenario walks its mission (its
        own controller on every phase; ``controller`` is refused there), and its summary is the
        walk's."""
        return self._run(log, log_rate, controller, None)

    def _run(self, log, log_rate, controller, kind) -> RunResult:
        path = None if log is None else os.fspath(log)
        return _result(*self._native.run(path, log_rate, controller, kind))

    def __repr__(self) -> str:
        return f"skinbot.Scenario({self.name!r}, controller={self.controller!r})"


def _result(summary: str, samples: Any, written: Any) -> RunResult:
    """A run's result from the native module's (summary JSON, columns, log written)."""
    samples = dict(samples)
    if "xdot_d" in samples:  # the old spelling, the same array
        samples["x_d_dot"] = samples["xdot_d"]
    if "segment" in samples:  # a walk's
        samples["segment"] = np.array(samples["segment"], dtype=str)
    return RunResult(json.loads(summary), samples, None if written is None else os.fspath(written))


def _register() -> None:
    """``skinbot/Tracking-v0`` for ``gymnasium.make``, when gymnasium is installed."""
    try:
        import gymnasium
    except ImportError:
        return
    if "skinbot/Tracking-v0" not in gymnasium.registry:
        gymnasium.register(id="skinbot/Tracking-v0", entry_point="skinbot.gym:TrackingEnv")


_register()
