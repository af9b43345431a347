"""CartPoleEnv against gymnasium's own CartPole-v1: spaces, check_env, and bit-exact trajectories."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleEnv as GymCartPole
from gymnasium.utils.env_checker import check_env

import polebench


def bits(a) -> bytes:
    return np.asarray(a).tobytes()


def test_check_env_passes():
    with warnings.catch_warnings():
        # CartPole-v1's own velocity bounds are infinite; the checker warns about that for both.
        warnings.filterwarnings("ignore", message=".*observation space (minimum|maximum) value is")
        check_env(polebench.CartPoleEnv(), skip_render_check=True)
        check_env(gym.make("polebench/CartPole-v1").unwrapped, skip_render_check=True)


def test_spaces_are_cartpole_v1s():
    ours, ref = polebench.CartPoleEnv(), GymCartPole()
    assert ours.action_space == ref.action_space
    assert ours.observation_space == ref.observation_space
    assert bits(ours.observation_space.high) == bits(ref.observation_space.high)


def test_reference_trajectories_bit_exact(reference_cases):
    """Every recorded case (tests/fixtures) from its exact start: our states equal the recorded
    hex floats and gymnasium's own env stepped here, the observations and flags too, including
    the steps past termination."""
    for case in reference_cases:
        s0 = [float.fromhex(v["hex"]) for v in case["init_state"]]
        ours = polebench.CartPoleEnv(max_episode_steps=None)
        ours.reset(options={"state": s0})
        ref = GymCartPole()
        ref.reset(seed=0)
        ref.state = np.array(s0, dtype=np.float64)
        for t, a in enumerate(case["actions"]):
            o, r, term, trunc, _ = ours.step(a)
            o_ref, r_ref, term_ref, _, _ = ref.step(a)
            recorded = [float.fromhex(v["hex"]) for v in case["states_after_step"][t]]
            assert bits(ours.state) == bits(np.array(recorded)), f"{case['name']} step {t}"
            assert bits(ours.state) == bits(ref.state), f"{case['name']} step {t}"
            assert bits(o) == bits(o_ref) and o.dtype == np.float32
            assert (r, term, trunc) == (r_ref, term_ref, False)
            assert term == case["terminated_flag"][t]


def test_random_trajectories_bit_exact_through_gym_make():
    """200 episodes from random starts (some wide enough to fail at once), set into gymnasium's
    `env.unwrapped.state`, through both `gym.make` stacks (TimeLimit included): every
    observation, reward and flag equal, with terminations and truncations at step 500 among them."""
    rng = np.random.default_rng(20240611)
    ours = gym.make("polebench/CartPole-v1")
    ref = gym.make("CartPole-v1")
    gain = polebench.lqr()
    ended = {"terminated": 0, "truncated at 500": 0}
    for ep in range(200):
        s0 = rng.uniform(-1, 1, 4) * np.array([0.5, 1.0, 0.15, 1.5])
        ours.reset(options={"state": s0})
        ref.reset(seed=ep)
        ref.unwrapped.state = s0.copy()
        balance = ep % 2 == 0  # half the episodes balanced by LQR, to reach the time limit
        obs = s0.astype(np.float32)
        for t in range(1, 501):
            a = int(gain.bang_bang(obs[None, :])[0]) if balance else int(rng.integers(2))
            obs, r, term, trunc, _ = ours.step(a)
            o_ref, r_ref, term_ref, trunc_ref, _ = ref.step(a)
            assert bits(obs) == bits(o_ref), f"episode {ep} step {t}"
            assert bits(ours.unwrapped.state) == bits(ref.unwrapped.state)
            assert (r, term, trunc) == (r_ref, term_ref, trunc_ref), f"episode {ep} step {t}"
            if term or trunc:
                break
        assert trunc == (t == 500), f"episode {ep} ended at step {t}"
        ended["terminated" if term else "truncated at 500"] += 1
    assert ended["terminated"] > 50 and ended["truncated at 500"] > 20, ended


@pytest.mark.parametrize("seed", [0, 1, 42, 2**32 + 5, 2**70 + 3])
def test_seeded_resets_draw_gymnasiums_starts(seed):
    ours, ref = polebench.CartPoleEnv(), GymCartPole()
    o, _ = ours.reset(seed=seed)
    o_ref, _ = ref.reset(seed=seed)
    assert bits(o) == bits(o_ref) and bits(ours.state) == bits(ref.state)
    for _ in range(3):  # later unseeded resets continue the same stream
        ours.reset()
        ref.reset()
        assert bits(ours.state) == bits(ref.state)
    lo, hi = ours.reset(seed=seed, options={"low": -0.2, "high": 0.1})[0], ref.reset(seed=seed, options={"low": -0.2, "high": 0.1})[0]
    assert bits(lo) == bits(hi)


def test_truncation_clock():
    """Constructed directly the env truncates itself at 500; through gym.make TimeLimit does, at
    make's max_episode_steps when given."""
    for env, limit in [
        (polebench.CartPoleEnv(), 500),
        (gym.make("polebench/CartPole-v1"), 500),
        (gym.make("polebench/CartPole-v1", max_episode_steps=20), 20),
    ]:
        env.reset(options={"state": [0.0, 0.0, 0.0, 0.0]})
        gain = polebench.lqr()
        obs = np.zeros(4, dtype=np.float32)
        for t in range(1, limit + 1):
            obs, _, term, trunc, _ = env.step(int(gain.bang_bang(obs[None, :])[0]))
            assert not term
            assert trunc == (t == limit), t
    assert gym.spec("polebench/CartPole-v1").max_episode_steps == 500


def test_bad_input_is_a_clear_python_error():
    env = polebench.CartPoleEnv()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    for bad in [2, -1, 0.5, "1"]:
        with pytest.raises(ValueError, match="invalid action"):
            env.step(bad)
    for bad in [[0.0, 0.0, 0.0], [0.0, np.nan, 0.0, 0.0]]:
        with pytest.raises(ValueError, match="options\\['state'\\]"):
            env.reset(options={"state": bad})
    with pytest.raises(ValueError, match="render_mode"):
        polebench.CartPoleEnv(render_mode="ansi")


def test_rgb_array_is_gymnasiums_drawing():
    pytest.importorskip("pygame", reason="pygame is not installed: rendering (as gymnasium's) needs it")
    ours = polebench.CartPoleEnv(render_mode="rgb_array")
    ref = GymCartPole(render_mode="rgb_array")
    ours.reset(seed=4)
    ref.reset(seed=4)
    for a in [1, 1, 0, 1]:
        ours.step(a)
        ref.step(a)
    frame = ours.render()
    assert frame.shape == (400, 600, 3) and np.array_equal(frame, ref.render())
    ours.close()
