"""The Gymnasium environment: a random residual policy against the BLF-fuzzy controller alone
(the zero residual), over a few episodes of the paper's tracking task.

    python -m pip install gymnasium
    python examples/python/residual_policy.py [EPISODES] [SECONDS]"""

import sys

import gymnasium
import numpy as np

import skinbot  # noqa: F401  (registers skinbot/Tracking-v0)


def episode(env, policy, seed, steps):
    obs, _ = env.reset(seed=seed)
    total, worst = 0.0, 0.0
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        worst = max(worst, float(np.abs(obs[:3]).max()))  # |e1| / b
        if terminated or truncated:
            break
    return total, worst, info.get("fault")


def main():
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
    env = gymnasium.make("skinbot/Tracking-v0")  # residual Cartesian force, 20 N an axis
    steps = int(seconds * 1000)
    rng = np.random.default_rng(0)
    policies = {
        "BLF-fuzzy alone (zero residual)": lambda obs: np.zeros(3, np.float32),
        "random residual, ±20 N": lambda obs: rng.uniform(-1, 1, 3).astype(np.float32),
    }
    for name, policy in policies.items():
        for seed in range(episodes):
            total, worst, fault = episode(env, policy, seed, steps)
            print(f"{name:34s} seed {seed}: return {total:10.2f}, max |e1|/b {worst:.3f}"
                  + (f", ended: {fault}" if fault else ""))


if __name__ == "__main__":
    main()
