"""Stable-Baselines3 on VectorCartPole (through polebench.sb3.SB3VecEnv). Skipped, saying so,
where torch or stable-baselines3 is not installed (CI installs neither)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("torch", reason="torch is not installed (CI does not install it): the SB3 tests need it")
pytest.importorskip("stable_baselines3", reason="stable-baselines3 is not installed: the SB3 tests need it")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor  # noqa: E402

from polebench.sb3 import SB3VecEnv  # noqa: E402


def test_sb3_vec_env_equals_dummy_vec_env_over_cartpole_v1():
    n = 4
    ours = SB3VecEnv(n)
    ref = DummyVecEnv([lambda: gym.make("CartPole-v1") for _ in range(n)])
    ours.seed(11)
    ref.seed(11)
    assert np.asarray(ours.reset()).tobytes() == np.asarray(ref.reset()).tobytes()
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(600):
        a = rng.integers(0, 2, n)
        o, r, d, info = ours.step(a)
        o_ref, r_ref, d_ref, info_ref = ref.step(a)
        assert o.tobytes() == o_ref.tobytes() and r.tobytes() == r_ref.tobytes() and (d == d_ref).all()
        for i in range(n):
            assert info[i].keys() == info_ref[i].keys()
            assert info[i]["TimeLimit.truncated"] == info_ref[i]["TimeLimit.truncated"]
            if d[i]:
                assert info[i]["terminal_observation"].tobytes() == info_ref[i]["terminal_observation"].tobytes()
        ends += int(d.sum())
    assert ends > 50


def test_sb3_ppo_trains_end_to_end():
    env = VecMonitor(SB3VecEnv(8, seed=0))
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, n_epochs=2, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=4096)
    assert model.num_timesteps >= 4096
    obs = env.reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (8,)
    assert len(model.ep_info_buffer) > 0  # VecMonitor saw finished episodes
    check_env(gym.make("polebench/CartPole-v1"), warn=False)
