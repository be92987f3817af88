"""strider.gym.BipedEnv passes Gymnasium's env checker and its resets are reproducible."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from strider.gym import OBS_SIZE, BipedEnv  # noqa: E402


@pytest.mark.parametrize("action_type", ["torque", "pd"])
def test_env_checker(action_type):
    check_env(BipedEnv(action_type=action_type, episode_seconds=1.0), skip_render_check=True)


def rollout(env, seed, n=30):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(env.action_space.low, env.action_space.high))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_reset_seed_is_reproducible():
    env = BipedEnv()
    a, ra = rollout(env, 3)
    b, rb = rollout(env, 3)
    c, _ = rollout(env, 4)
    assert a.shape[1] == OBS_SIZE
    assert np.array_equal(a, b) and np.array_equal(ra, rb)
    assert not np.array_equal(a[0], c[0])


def test_standing_pd_is_healthy_and_a_limp_biped_falls():
    env = BipedEnv(action_type="pd", episode_seconds=1.0)
    obs, _ = env.reset(seed=0)
    hold = obs[7:15] / env.action_scale
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, _ = env.step(hold)
        total += r
        steps += 1
        if term or trunc:
            break
    assert trunc and not term and steps == 100
    env = BipedEnv(action_type="torque", aligner=(0.0, 0.0), episode_seconds=5.0)
    env.reset(seed=0)
    for _ in range(500):
        _, _, term, trunc, info = env.step(np.zeros(8))
        if term or trunc:
            break
    assert term and info["t"] < 5.0
    assert info["fall"] is not None and info["numerical_failure"] is None
