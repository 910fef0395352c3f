"""A controller of your own, in Python: a Cartesian PD law through the Jacobian transpose,
τ = Jᵀ (Kp (x_d − x) + Kd (ẋ_d − ẋ)), on the paper's plant (the plant and RK4 run in Rust).

    python examples/python/pd_controller.py [scenario.toml]

The paper's sliding-mode scenario is used by default: its controller has no barrier, so the
PD law's larger errors do not end the run."""

import sys
from pathlib import Path

import numpy as np

import skinbot

KP, KD = 4.0e4, 6.0e2  # N/m, N·s/m


def jacobian(q):
    """J of MODEL.md eq. (10), k = 1 m/rad."""
    (tr, ts, tp) = q
    sr, cr, sp, cp = np.sin(tr), np.cos(tr), np.sin(tp), np.cos(tp)
    r = ts
    return np.array([
        [-r * sr * cp, cr * cp, -r * sp * cr],
        [r * cr * cp, sr * cp, -r * sp * sr],
        [0.0, sp, r * cp],
    ])


def pd(t, q, qd, reference):
    x_d, xdot_d, _ = reference
    j = jacobian(q)
    (tr, ts, tp) = q
    x = ts * np.array([np.cos(tp) * np.cos(tr), np.cos(tp) * np.sin(tr), np.sin(tp)])
    xdot = j @ qd
    return j.T @ (KP * (x_d - x) + KD * (xdot_d - xdot))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    root = Path(__file__).resolve().parents[2]
    path = argv[0] if argv else root / "scenarios" / "paper-smc.toml"
    s = skinbot.Scenario.load(path)
    r = s.run(controller=pd)
    e = np.abs(r.samples["e1"]).max(axis=0)
    print(f"{s.name}, a Python PD controller: completed {r.summary['completed']}, "
          f"max |e1| = {e[0] * 1e3:.2f} {e[1] * 1e3:.2f} {e[2] * 1e3:.2f} mm")
    return r


if __name__ == "__main__":
    main()
