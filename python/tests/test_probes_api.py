"""Probes of the Python API's argument checks, each class with at least two instances: reset
bounds as gymnasium checks them, non-finite observations refused by every policy entry point,
`profile`'s settings bounded by the command line's declaration, construction cost, messages
that name the argument, bool and float actions refused where gymnasium refuses them."""

from __future__ import annotations

import json
import subprocess
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv

import polebench
from polebench import _core


def sync(n: int) -> SyncVectorEnv:
    return SyncVectorEnv([lambda: gym.make("CartPole-v1") for _ in range(n)])


def outcome(f):
    """The exception type a call raises, or None when it returns."""
    try:
        f()
    except Exception as e:  # noqa: BLE001 - the type is what is compared
        return type(e)
    return None


# --- defect 4: every reset option path agrees with gymnasium --------------------------------

BOUNDS = [
    {"low": 1, "high": 0},  # reversed
    {"low": 0.5},  # low alone above the default high
    {"high": -0.5},  # high alone below the default low
    {"low": "a"},  # not a number
    {"low": [0.0, 0.1]},  # not one number
    {"low": np.nan},  # numpy's uniform refuses a non-finite range
    {"low": -np.inf, "high": 0.0},
    {"low": 0.01, "high": 0.01},  # an empty interval is taken
    {"low": -0.5},  # low alone, below the default high: taken
    {"low": "-0.2", "high": np.float32(0.1)},  # what float() takes is taken
]


@pytest.mark.parametrize("options", BOUNDS, ids=repr)
def test_reset_bounds_raise_what_sync_vector_env_and_cartpole_env_raise(options):
    expected = outcome(lambda: sync(3).reset(seed=0, options=dict(options)))
    assert outcome(lambda: polebench.VectorCartPole(3).reset(seed=0, options=dict(options))) is expected
    assert outcome(lambda: polebench.CartPoleEnv().reset(seed=0, options=dict(options))) is expected
    if expected is None:
        ours, _ = polebench.VectorCartPole(3).reset(seed=0, options=dict(options))
        ref, _ = sync(3).reset(seed=0, options=dict(options))
        assert ours.tobytes() == ref.tobytes()


def test_refused_bounds_name_the_option_and_change_nothing():
    env = polebench.VectorCartPole(2)
    env.reset(seed=1)
    before = env.states()
    for bad in ({"low": 1, "high": 0}, {"low": 0.5}):
        with pytest.raises(ValueError, match=r"options\['low'\]"):
            env.reset(seed=5, options=bad)
    assert env.states().tobytes() == before.tobytes()


def test_reset_mask_is_refused_as_sync_vector_env_refuses_it():
    for bad in ([True, False, True], np.array([1, 0, 1]), np.ones(2, dtype=bool), np.zeros(3, dtype=bool)):
        expected = outcome(lambda: sync(3).reset(options={"reset_mask": bad}))
        assert expected is not None
        assert outcome(lambda: polebench.VectorCartPole(3).reset(options={"reset_mask": bad})) is expected


# --- defect 5: non-finite observations refused by every policy entry point --------------------


@pytest.fixture(scope="module")
def checkpoint(polebench_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("ckpt")
    run = subprocess.run(
        [polebench_bin, "train", "--budget", "2048", "--seed", "3", "--out", str(out), "--ignore-load", "--json"],
        check=True, capture_output=True, text=True,
    )
    return json.loads(run.stdout)["checkpoint"]


NON_FINITE = [
    (np.array([[np.nan, 0, 0, 0]]), "row 0, column 0 is NaN"),
    (np.array([[0, 0, 0, 0], [0, 0, np.inf, 0]]), "row 1, column 2 is inf"),
    (np.array([[0, -np.inf, 0, 0]], dtype=np.float32), "row 0, column 1 is -inf"),
]


@pytest.mark.parametrize("obs,where", NON_FINITE, ids=["nan", "inf", "-inf f32"])
def test_a_checkpoint_refuses_non_finite_observations_naming_row_and_column(checkpoint, obs, where):
    with pytest.raises(ValueError, match=where):
        polebench.load_policy(checkpoint)(obs)


def test_a_checkpoint_refuses_a_state_beyond_float32_range(checkpoint):
    with pytest.raises(ValueError, match="row 0, column 3 .*float32"):
        polebench.load_policy(checkpoint)(np.array([[0, 0, 0, 1e300]]))


@pytest.mark.parametrize("obs,where", NON_FINITE[:2], ids=["nan", "inf"])
def test_the_lqr_law_refuses_non_finite_observations(obs, where):
    with pytest.raises(ValueError, match=where):
        polebench.lqr().bang_bang(obs)


# --- defect 6: profile's settings bounded by the command line's declaration ------------------


def test_profile_bounds_are_the_libraries():
    b = _core.profile_bounds()
    assert b["noisy_episodes"] == (1, 2000) and b["noisy_iterations"] == (1, 60)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"noisy_iterations": 0}, r"noisy_iterations: 0 \(need 1..=60\)"),
        ({"noisy_iterations": 100000}, r"noisy_iterations: 100000"),
        ({"noisy_episodes": 10**6}, r"noisy_episodes: 1000000 \(need 1..=2000\)"),
        ({"noisy_episodes": 0}, r"noisy_episodes: 0"),
        ({"noisy_episodes": -1}, r"noisy_episodes: -1"),
    ],
)
def test_profile_refuses_settings_out_of_bounds_before_any_episode(kwargs, match):
    calls = []

    def policy(obs):
        calls.append(len(obs))
        return np.zeros(len(obs), dtype=np.int64)

    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        polebench.profile(policy, **kwargs)
    assert calls == [] and time.perf_counter() - t0 < 5.0
    with pytest.raises(ValueError, match=match):
        _core.robustness(policy, False, kwargs.get("noisy_episodes"), kwargs.get("noisy_iterations"))


@pytest.mark.parametrize("kwargs", [{"noisy_episodes": 2.5}, {"noisy_iterations": True}, {"noisy_episodes": "3"}])
def test_profile_settings_must_be_ints(kwargs):
    with pytest.raises(TypeError, match=next(iter(kwargs))):
        polebench.profile(lambda o: np.zeros(len(o), dtype=np.int64), **kwargs)


# --- papercut 4: construction is O(n) in Rust -------------------------------------------------


def test_a_million_environments_construct_quickly_and_differ():
    t0 = time.perf_counter()
    env = polebench.VectorCartPole(10**6)
    took = time.perf_counter() - t0
    assert env.num_envs == 10**6
    obs, _ = env.reset()
    # Fresh entropy per environment: no two of the first thousand starts agree.
    assert len({row.tobytes() for row in obs[:1000]}) == 1000
    assert took < 3.0, took  # the Python loop took 6.8 s; generous for a shared machine


# --- papercut 5: every argument checked with a message naming it ------------------------------


@pytest.mark.parametrize("bad", [-1, 0, 2**40, 2**70])
def test_max_episode_steps_out_of_range_is_a_value_error_naming_it(bad):
    for make in (lambda: polebench.VectorCartPole(2, max_episode_steps=bad), lambda: polebench.CartPoleEnv(max_episode_steps=bad)):
        with pytest.raises(ValueError, match="max_episode_steps"):
            make()


@pytest.mark.parametrize("bad", [1.5, 2.0, True, "500"])
def test_max_episode_steps_must_be_an_int(bad):
    for make in (lambda: polebench.VectorCartPole(2, max_episode_steps=bad), lambda: polebench.CartPoleEnv(max_episode_steps=bad)):
        with pytest.raises(TypeError, match="max_episode_steps"):
            make()


def test_max_episode_steps_takes_numpy_ints():
    env = polebench.CartPoleEnv(max_episode_steps=np.int64(3))
    env.reset(seed=0)
    assert [env.step(0)[3] for _ in range(3)] == [False, False, True]
    assert polebench.VectorCartPole(2, max_episode_steps=np.uint16(7))._core.num_envs == 2


@pytest.mark.parametrize("bad", [1.5, 0, -3, 2**30, "4"])
def test_num_envs_is_checked_with_a_message_naming_it(bad):
    with pytest.raises((TypeError, ValueError), match="num_envs"):
        polebench.VectorCartPole(bad)


@pytest.mark.parametrize("state", [[0, 0, 0], [[0, 0], [0, 0]], "abcd", [0, 0, 0, np.nan], [[0, 0, 0, 0]] * 3])
def test_bad_exact_states_are_value_errors_naming_the_option(state):
    for env in (polebench.VectorCartPole(2), polebench.CartPoleEnv()):
        with pytest.raises(ValueError, match=r"options\['state'\]|state"):
            env.reset(options={"state": state})


@pytest.mark.parametrize(
    "state",
    [[0, 0, 0, 1.7976931348623157e308], [1e300, 0, 0, 0], [[0, 0, 0, 0], [0, 0, -1001.0, 0]], [0, 0, 0, np.inf]],
)
def test_exact_states_beyond_the_clis_bound_are_refused(state):
    """The bound is the CLI's (`render`, `rollout`, `act`), read from the same Rust constant."""
    assert _core.STATE_BOUND == 1000.0
    envs = [polebench.VectorCartPole(2)]
    if np.ndim(state) == 1:
        envs.append(polebench.CartPoleEnv())
    for env in envs:
        with pytest.raises(ValueError, match=r"options\['state'\].*(outside ±1000|within ±1000)"):
            env.reset(options={"state": state})


def test_an_exact_state_on_the_bound_is_taken():
    for env in (polebench.VectorCartPole(2), polebench.CartPoleEnv()):
        env.reset(options={"state": [0.0, 0.0, 0.0, 1000.0]})


@pytest.mark.parametrize("seed", [1.5, "7", np.int64(3), -1, [1, 2.5]])
def test_bad_seeds_name_the_seed(seed):
    with pytest.raises((TypeError, ValueError), match="seed"):
        polebench.VectorCartPole(2).reset(seed=seed)


def test_a_seed_wider_than_64_bits_is_gymnasiums():
    ours, _ = polebench.VectorCartPole(2).reset(seed=2**100)
    ref, _ = sync(2).reset(seed=2**100)
    assert ours.tobytes() == ref.tobytes()


@pytest.mark.parametrize("bad", [np.zeros(4), 3, None])
def test_policy_constructor_names_the_path(bad):
    with pytest.raises(TypeError, match="invalid path"):
        polebench.Policy(bad)


@pytest.mark.parametrize("obs", [np.zeros(4), np.zeros((2, 3)), "x", np.zeros((1, 2, 4))])
def test_policy_call_names_the_observations(checkpoint, obs):
    with pytest.raises((TypeError, ValueError), match="observations"):
        polebench.load_policy(checkpoint)(obs)


@pytest.mark.parametrize("R", [np.array([[1.0]]), [1.0], 1, np.float32(1.0)])
def test_lqr_takes_a_one_by_one_r(R):
    assert np.array_equal(polebench.lqr(R=R).K, polebench.lqr(R=1.0).K)


@pytest.mark.parametrize("R,Q", [(np.eye(2), None), ("a", None), (1.0, "abcd"), (1.0, [1, 2, 3])])
def test_lqr_bad_weights_name_the_weight(R, Q):
    with pytest.raises(ValueError, match="weight"):
        polebench.lqr(Q=Q, R=R)


@pytest.mark.parametrize("a", [np.array([2**63, 0], dtype=np.uint64), np.array([2**64 - 1, 1], dtype=np.uint64)])
def test_a_huge_unsigned_action_is_reported_as_given(a):
    env = polebench.VectorCartPole(2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=f"{int(a[0])} for environment 0"):
        env.step(a)


# --- papercut 6: bool actions refused as SyncVectorEnv refuses them ---------------------------


@pytest.mark.parametrize("a", [np.array([True, False]), np.ones(2, dtype=bool)])
def test_bool_actions_are_refused_like_sync_vector_env(a):
    ref = sync(2)
    ref.reset(seed=0)
    assert outcome(lambda: ref.step(a)) is not None
    env = polebench.VectorCartPole(2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="bool"):
        env.step(a)
    single = polebench.CartPoleEnv()
    single.reset(seed=0)
    with pytest.raises(ValueError):
        single.step(np.bool_(True))


# --- papercut 7: float actions of a discrete policy are refused, saying what to return -------


@pytest.mark.parametrize("value", [0.0, 1.0])
def test_profile_refuses_float_actions_and_says_what_to_return(value):
    policy = lambda o: np.full(len(o), value)  # noqa: E731
    with pytest.raises(ValueError, match="integers 0 or 1.*forces=True"):
        polebench.profile(policy, noisy_episodes=2, noisy_iterations=1)
    with pytest.raises(ValueError, match="integers 0 or 1"):
        _core.episodes(policy, np.zeros((2, 4)))


def test_profile_with_forces_true_takes_float_forces_and_refuses_ints():
    k = polebench.lqr().K
    ok, _ = _core.episodes(lambda o: np.clip(o @ -k, -10, 10), np.zeros((2, 4)), 50, True, True)
    assert ok.all()
    with pytest.raises(ValueError, match="float forces"):
        _core.episodes(lambda o: np.zeros(len(o), dtype=np.int64), np.zeros((2, 4)), 50, True, True)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: _core.episodes(lambda o: np.zeros(len(o), dtype=np.int64), np.zeros((1, 4)), -1), "max_episode_steps"),
        (lambda: _core.episodes(lambda o: np.zeros(len(o), dtype=np.int64), np.zeros((1, 4)), 2**40), "max_episode_steps"),
        (lambda: _core.widened_states(0.1, -1, 0), "invalid n"),
        (lambda: _core.widened_states(0.1, 4, -1), "invalid seed"),
        (lambda: _core.widened_states(np.nan, 4, 0), "invalid width"),
    ],
)
def test_the_core_functions_name_their_integer_arguments(call, match):
    with pytest.raises((TypeError, ValueError), match=match):
        call()


def test_a_huge_refused_width_prints_in_a_few_characters():
    with pytest.raises(ValueError) as e:
        _core.widened_states(-1e300, 4, 0)
    assert "-1.000e300" in str(e.value) and len(str(e.value)) < 80
