"""``skinbot/Tracking-v0``: the paper's tracking task (or any scenario on the plane) as a
Gymnasium environment, one control period (1 ms in the paper) a step.

Actions are float32 in [-1, 1]³, scaled by documented limits:

- ``action_mode="residual"`` (the default): a Cartesian force ``a * force_limit`` (N, default
  20 N an axis) added to the BLF-fuzzy controller's Fx, τ = Jᵀ (Fx + f);
- ``action_mode="torque"``: the joint torque ``a * torque_limit`` (N·m, default
  (300, 100, 150), above the paper run's largest |τ|, 293, 68 and 141 N·m), in place of the
  controller's.

Observations are float32, 19 values, each clipped to its bound:

====================  ===  ======================================  ===========
value                 n    what                                    bound
====================  ===  ======================================  ===========
e1 / b                3    the tracking error against the barrier  ±2
ė1                    3    ẋ − ẋ_d, m/s                            ±1
x_d                   3    the reference position, m               ±10
ẋ_d                   3    its velocity, m/s                       ±10
q                     3    θr, θs, θp (rad)                        ±10
q̇                     3    rad/s                                   ±50
adhesion margin       1    the holder's cups (≤ 0: they let go)    [-100, 1]
====================  ===  ======================================  ===========

The reward of a step is ``-Σ (e1_i / b_i)² - 0.01 Σ (Δτ_i / torque_limit_i)² + 0.01 ·
clip(margin, -10, 1)``: the tracking error against b, the torque's variation (chattering) and
the cups' margin. An episode is ``terminated`` by a fault of the run (a barrier breach: |e1| ≥ b;
a guard; an adhesion loss when the scenario's ``[adhesion] stop_on_loss`` is set; a non-finite
action) and ``truncated`` at the scenario's duration. ``reset(seed=...)`` draws, with
``self.np_random``, the initial position offset uniformly in ±``max_offset`` m an axis (default
2 mm) and every phase of the disturbance uniformly in [0°, 360°).
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from . import Scenario
from ._skinbot import ENV_STATE, OBS_HIGH, OBS_LOW, NativeEnv

_OFFSETS: dict[str, slice] = {}
_at = 0
for _name, _n in ENV_STATE:
    _OFFSETS[_name] = slice(_at, _at + _n)
    _at += _n


class TrackingEnv(gymnasium.Env):
    """The tracking task of a scenario on the plane (default: the paper's, built in)."""

    metadata = {"render_modes": ["ansi"], "render_fps": 1000}

    def __init__(
        self,
        scenario: Scenario | str | os.PathLike[str] | None = None,
        action_mode: str = "residual",
        force_limit: float | tuple[float, float, float] = 20.0,
        torque_limit: tuple[float, float, float] = (300.0, 100.0, 150.0),
        max_offset: float = 0.002,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: must be None or 'ansi'")
        if scenario is None:
            scenario = Scenario.paper()
        elif not isinstance(scenario, Scenario):
            scenario = Scenario.load(scenario)
        if not (np.isfinite(max_offset) and max_offset >= 0):
            raise ValueError(f"max_offset {max_offset!r}: must be finite and >= 0 (m)")
        self.scenario = scenario
        self.action_mode = action_mode
        self.render_mode = render_mode
        self.force_limit = tuple(np.broadcast_to(np.asarray(force_limit, dtype=np.float64), (3,)).tolist())
        self.torque_limit = tuple(np.asarray(torque_limit, dtype=np.float64).reshape(3).tolist())
        self.max_offset = float(max_offset)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        self.observation_space = spaces.Box(
            np.array(OBS_LOW, dtype=np.float32), np.array(OBS_HIGH, dtype=np.float32), dtype=np.float32
        )
        self._native = NativeEnv(scenario._native, action_mode, self.force_limit, self.torque_limit)
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        overrides: dict[str, Any] = {
            "initial.position_offset": rng.uniform(-self.max_offset, self.max_offset, 3).tolist(),
        }
        for i in range(self.scenario._native.disturbance_terms):
            overrides[f"disturbance.terms.{i}.phase_deg"] = rng.uniform(0.0, 360.0, 3).tolist()
        obs = self._native.reset(overrides)
        self._started = True
        return obs, {"t": 0.0}

    def step(self, action):
        if not self._started:
            raise RuntimeError("step before reset: call reset() first")
        a = np.asarray(action, dtype=np.float64).reshape(3)
        obs, reward, terminated, truncated, t, fault = self._native.step((float(a[0]), float(a[1]), float(a[2])))
        info: dict[str, Any] = {"t": t}
        if fault is not None:
            info["fault"] = fault
        return obs, reward, terminated, truncated, info

    def state(self) -> dict[str, np.ndarray]:
        """The simulation after the last step: t, q, qd, x, xdot, x_d, xdot_d, e1, tau,
        adhesion_margin, normal_force and barrier (b), float64."""
        st = self._native.state()
        return {k: st[sl].copy() for k, sl in _OFFSETS.items()}

    def render(self):
        if self.render_mode != "ansi" or not self._started:
            return None
        s = self.state()
        e1, tau = s["e1"] * 1e3, s["tau"]
        return (
            f"t {s['t'][0]:8.3f} s  e1 {e1[0]:+.3f} {e1[1]:+.3f} {e1[2]:+.3f} mm  "
            f"tau {tau[0]:+8.2f} {tau[1]:+8.2f} {tau[2]:+8.2f} N·m"
        )
