"""Environment steps per second through gymnasium.make (a benchmark, not a test):

    .venv/bin/python crates/skinbot-py/bench_env.py [STEPS]

with a fixed action (zero residual), the paper's scenario, 5 repetitions; prints the median."""

import statistics
import sys
import time

import gymnasium
import numpy as np

import skinbot  # noqa: F401  (registers skinbot/Tracking-v0)

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
env = gymnasium.make("skinbot/Tracking-v0")
action = np.zeros(3, np.float32)
rates = []
for rep in range(5):
    env.reset(seed=rep)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
    rates.append(steps / (time.perf_counter() - t0))
print(f"skinbot/Tracking-v0 via gymnasium.make: {statistics.median(rates):,.0f} steps/s "
      f"(median of 5 x {steps} steps; {min(rates):,.0f}-{max(rates):,.0f})")

# the overhead of a Python controller= per control period: the paper run with a controller
# that returns a constant torque, against the run without one (its own controller)
import skinbot as _s  # noqa: E402

s = _s.Scenario.paper(overrides={"controller.kind": "smc"})  # no barrier: the run completes
zero = np.zeros(3)
times = {"native": [], "python": []}
for rep in range(5):
    t0 = time.perf_counter()
    s.run(log_rate=10)
    times["native"].append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    r = s.run(log_rate=10, controller=lambda t, q, qd, ref: zero)
    times["python"].append(time.perf_counter() - t0)
n = r.summary["steps"]
over = (statistics.median(times["python"]) - statistics.median(times["native"])) / n
print(f"a Python controller= costs {over * 1e6:.2f} µs a control period over the run's own "
      f"({n} periods; run {statistics.median(times['native']) * 1e3:.1f} ms without, "
      f"{statistics.median(times['python']) * 1e3:.1f} ms with)")
