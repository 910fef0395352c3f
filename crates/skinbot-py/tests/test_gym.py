"""The Gymnasium environment: the checker, seeding, and its physics against the run's."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skinbot
import skinbot.gym


def test_the_checker_passes_without_a_warning():
    env = gymnasium.make("skinbot/Tracking-v0")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    assert "render_modes" in env.unwrapped.metadata


def rollout(seed, steps=1500, mode="residual"):
    env = gymnasium.make("skinbot/Tracking-v0", action_mode=mode)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample() * 0.2)
        out.append(obs)
        rewards.append(r)
        assert not (term or trunc)
    return np.array(out), np.array(rewards)


def test_the_same_seed_gives_the_same_trajectory():
    a, ra = rollout(7)
    b, rb = rollout(7)
    assert np.array_equal(a, b) and np.array_equal(ra, rb)
    c, _ = rollout(8)
    assert not np.array_equal(a[0], c[0]), "another seed draws another initial offset"
    # returned arrays are new ones, never a reused buffer
    env = skinbot.gym.TrackingEnv()
    o0, _ = env.reset(seed=1)
    o1 = env.step(np.zeros(3, np.float32))[0]
    assert o0 is not o1 and not np.shares_memory(o0, o1)


def test_a_zero_residual_is_the_blf_fuzzy_run():
    """The environment's reset draws an offset and phases; the same scenario run by
    Scenario.run with those overrides gives the same e1, period by period, bit for bit."""
    env = skinbot.gym.TrackingEnv()
    env.reset(seed=11)
    # gymnasium's np_random for a seed is PCG64 seeded by the same SeedSequence
    _, seed_rng = gymnasium.utils.seeding.np_random(11)
    rng = np.random.Generator(np.random.PCG64(seed_rng))
    offset = rng.uniform(-0.002, 0.002, 3).tolist()
    overrides = {"initial.position_offset": offset}
    for i in range(2):
        overrides[f"disturbance.terms.{i}.phase_deg"] = rng.uniform(0.0, 360.0, 3).tolist()
    run = skinbot.Scenario.paper(overrides=overrides).run()
    e1 = run.samples["e1"]
    for k in range(1, 3000):
        env.step(np.zeros(3, np.float32))
        assert np.array_equal(env.state()["e1"], e1[k]), k


def test_torque_actions_are_scaled_and_a_breach_terminates():
    env = skinbot.gym.TrackingEnv(action_mode="torque")
    env.reset(seed=3)
    a = np.array([0.5, -0.25, 1.0], np.float32)
    env.step(a)
    assert np.array_equal(env.state()["tau"], a.astype(np.float64) * np.array([300.0, 100.0, 150.0]))
    # full torque on θr drives x out of the barrier: a fault ends the episode
    for k in range(5000):
        _, _, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0], np.float32))
        if term:
            assert info["fault"].startswith("barrier reached on x"), info
            break
        assert not trunc
    else:
        pytest.fail("no breach in 5 s of full torque")
    with pytest.raises(ValueError):
        skinbot.gym.TrackingEnv(action_mode="velocity")


def test_an_episode_is_truncated_at_the_duration():
    env = skinbot.gym.TrackingEnv(skinbot.Scenario.paper(overrides={"simulation.duration_s": 0.05}))
    env.reset(seed=0)
    ends = [env.step(np.zeros(3, np.float32))[3] for _ in range(50)]
    assert ends[-1] and not any(ends[:-1])
