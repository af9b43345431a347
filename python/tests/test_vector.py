"""VectorCartPole against gymnasium's SyncVectorEnv over CartPole-v1: the same seeds give the
same starts, and every step's outputs, autoresets and infos are identical bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import polebench

MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP]


def bits(a) -> bytes:
    return np.asarray(a).tobytes()


def sync(n: int, mode=AutoresetMode.NEXT_STEP) -> SyncVectorEnv:
    return SyncVectorEnv([lambda: gym.make("CartPole-v1") for _ in range(n)], autoreset_mode=mode)


def ref_states(ref: SyncVectorEnv) -> np.ndarray:
    return np.stack([e.unwrapped.state for e in ref.envs])


def assert_same_infos(info, info_ref):
    assert info.keys() == info_ref.keys()
    for k, v in info_ref.items():
        if k == "final_obs":
            assert [None if x is None else bits(x) for x in info[k]] == [None if x is None else bits(x) for x in v]
        elif isinstance(v, np.ndarray):
            assert bits(info[k]) == bits(v) and info[k].dtype == v.dtype, k
        else:
            assert info[k] == v, k


def run_lockstep(ours, ref, steps: int, rng) -> dict:
    """Even environments balanced by LQR (they reach the 500-step limit), odd ones random."""
    n = ours.num_envs
    gain = polebench.lqr()
    balanced = np.arange(n) % 2 == 0
    obs = ours.states().astype(np.float32)  # the current observations
    seen = {"terminated": 0, "truncated": 0, "autoreset steps": 0}
    for t in range(steps):
        a = np.where(balanced, gain.bang_bang(obs), rng.integers(0, 2, n))
        obs, r, te, tr, info = ours.step(a)
        o_ref, r_ref, te_ref, tr_ref, info_ref = ref.step(a)
        assert bits(obs) == bits(o_ref), f"step {t}"
        assert bits(r) == bits(r_ref) and r.dtype == r_ref.dtype
        assert bits(te) == bits(te_ref) and bits(tr) == bits(tr_ref), f"step {t}"
        assert bits(ours.states()) == bits(ref_states(ref)), f"step {t}"
        assert_same_infos(info, info_ref)
        seen["terminated"] += int(te.sum())
        seen["truncated"] += int(tr.sum())
        seen["autoreset steps"] += int((r == 0).sum())
    return seen


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_seeded_run_equals_sync_vector_env(mode):
    n = 6
    ours, ref = polebench.VectorCartPole(n, autoreset_mode=mode), sync(n, mode)
    assert ours.metadata["autoreset_mode"] == mode
    obs, info = ours.reset(seed=7)
    o_ref, info_ref = ref.reset(seed=7)
    assert bits(obs) == bits(o_ref) and obs.dtype == np.float32 and info == info_ref == {}
    seen = run_lockstep(ours, ref, 2500, np.random.default_rng(1))
    assert seen["terminated"] > 100 and seen["truncated"] >= 3, seen
    # NEXT_STEP spends a step (reward 0) on each reset; SAME_STEP never does.
    assert (seen["autoreset steps"] > 100) == (mode == AutoresetMode.NEXT_STEP), seen


def test_default_mode_is_gymnasiums_next_step():
    env = polebench.VectorCartPole(2)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP == sync(1).metadata["autoreset_mode"]


def test_exact_starts_and_reset_mask_equal_sync_vector_env():
    n = 5
    rng = np.random.default_rng(5)
    ours, ref = polebench.VectorCartPole(n), sync(n)
    ours.reset(seed=3)
    ref.reset(seed=3)
    starts = rng.uniform(-1, 1, (n, 4)) * np.array([0.3, 0.5, 0.1, 0.8])
    ours.reset(options={"state": starts})
    for e, s in zip(ref.envs, starts):
        e.unwrapped.state = s.copy()
    run_lockstep(ours, ref, 700, rng)
    mask = np.array([True, False, True, True, False])
    obs, _ = ours.reset(seed=99, options={"reset_mask": mask.copy()})
    o_ref, _ = ref.reset(seed=99, options={"reset_mask": mask.copy()})
    assert bits(obs) == bits(o_ref)
    run_lockstep(ours, ref, 700, rng)
    # One state for every environment broadcasts.
    obs, _ = ours.reset(options={"state": [0.0, 0.1, 0.0, -0.1]})
    assert bits(obs) == bits(np.tile(np.array([0.0, 0.1, 0.0, -0.1], dtype=np.float32), (n, 1)))


def test_sub_env_i_is_cartpole_env_seeded_s_plus_i():
    ours = polebench.VectorCartPole(3)
    obs, _ = ours.reset(seed=2**40)
    for i in range(3):
        o, _ = polebench.CartPoleEnv().reset(seed=2**40 + i)
        assert bits(obs[i]) == bits(o)


def test_make_vec_builds_it_and_wrappers_work():
    venv = gym.make_vec("polebench/CartPole-v1", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, polebench.VectorCartPole)
    # CleanRL's episode statistics wrapper, as with SyncVectorEnv.
    env = gym.wrappers.vector.RecordEpisodeStatistics(polebench.VectorCartPole(4))
    env.reset(seed=0)
    returns = []
    for _ in range(200):
        _, _, te, tr, info = env.step(env.action_space.sample())
        if "episode" in info:
            returns += list(info["episode"]["r"][info["_episode"]])
    assert len(returns) > 10 and all(r >= 1 for r in returns)


def test_bad_input_is_a_clear_python_error_and_changes_nothing():
    with pytest.raises(ValueError, match="num_envs"):
        polebench.VectorCartPole(0)
    env = polebench.VectorCartPole(3)
    with pytest.raises(ValueError, match="has not been reset"):
        env.step(np.zeros(3, dtype=np.int64))
    env.reset(seed=0)
    before = env.states()
    for bad, msg in [
        (np.array([0, 2, 1]), "2 for environment 1"),
        (np.array([0, -1, 1]), "-1 for environment 1"),
        (np.zeros(4, dtype=np.int64), "shape \\[4\\] for 3 environments"),
        (np.zeros(3), "dtype float64"),
        (np.zeros((3, 1), dtype=np.int64), "shape"),
    ]:
        with pytest.raises(ValueError, match=msg):
            env.step(bad)
    assert bits(env.states()) == bits(before)
    env.step([0, 1, True])  # lists and other integer dtypes are taken
    env.step(np.array([1, 0, 1], dtype=np.uint8))
    with pytest.raises(ValueError, match="3 seeds for 2|seeds for"):
        polebench.VectorCartPole(2).reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": np.zeros((2, 4))})
    with pytest.raises(ValueError, match="finite"):
        env.reset(options={"state": [0.0, np.inf, 0.0, 0.0]})
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.zeros(3, dtype=bool)})


def test_environment_i_does_not_depend_on_the_batch_size():
    """Same seed, same bits whatever the batch: the first 4 environments of a 64-environment batch
    run exactly as a 4-environment batch does under the same actions, autoresets included."""
    small, large = polebench.VectorCartPole(4), polebench.VectorCartPole(64)
    o_small, _ = small.reset(seed=11)
    o_large, _ = large.reset(seed=11)
    rng = np.random.default_rng(2)
    ended = 0
    for t in range(600):
        a = rng.integers(0, 2, 64)
        o_small, r_small, te, tr, _ = small.step(a[:4])
        o_large, r_large, te_l, tr_l, _ = large.step(a)
        assert bits(o_small) == bits(o_large[:4]) and bits(r_small) == bits(r_large[:4]), f"step {t}"
        assert bits(te) == bits(te_l[:4]) and bits(tr) == bits(tr_l[:4]), f"step {t}"
        ended += int((te | tr).sum())
    assert ended > 20  # random actions end many episodes: the autoresets were exercised
