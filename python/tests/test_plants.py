"""The further plants from Python: Pendulum-v1 and Acrobot-v1 against gymnasium's own
environments bit for bit (single and vector, through autoresets), the recorded trajectories of
tests/fixtures, gymnasium's check_env on all three registered ids, and bad inputs refused naming
the argument."""

from __future__ import annotations

import json
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.acrobot import AcrobotEnv as GymAcrobot
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import polebench
from polebench import _core

from conftest import FIXTURES
from test_vector import assert_same_infos

SEEDS = [0, 1, 7, 12345, 2**40 + 3]


def bits(a) -> bytes:
    return np.asarray(a).tobytes()


def pendulum_action(rng: np.random.Generator) -> np.ndarray:
    """Mostly inside [−2, 2], one in four outside it (as far as ±1e38 and ±inf)."""
    if rng.random() < 0.75:
        return rng.uniform(-2.0, 2.0, size=(1,)).astype(np.float32)
    return np.array([rng.choice([3.0, -3.0, 2.0000002, -1e6, 1e38, -np.inf, np.inf])], dtype=np.float32)


def acrobot_action(rng: np.random.Generator, obs: np.ndarray):
    """Energy pumping (torque against θ̇₁, which reaches the goal; tools/record_acrobot_reference.py)
    or uniform, in several int types."""
    a = (0 if obs[4] > 0 else 2) if rng.random() < 0.8 else int(rng.integers(0, 3))
    return [a, np.int64(a), np.int32(a)][int(rng.integers(0, 3))]


def lockstep(ours, ref, action, steps: int, seed: int) -> dict:
    """Step `ours` and `ref` together through `steps` steps, resetting both (with a new seed, or
    none) when an episode ends; every output and the state compared bit for bit."""
    rng = np.random.default_rng(seed)
    obs, _ = ours.reset(seed=seed)
    o_ref, _ = ref.reset(seed=seed)
    assert bits(obs) == bits(o_ref) and obs.dtype == o_ref.dtype
    seen = {"terminated": 0, "truncated": 0, "episodes": 1}
    for t in range(steps):
        a = action(rng, obs)
        obs, r, te, tr, _ = ours.step(a)
        o_ref, r_ref, te_ref, tr_ref, _ = ref.step(a)
        where = f"seed {seed} step {t} action {a!r}"
        assert bits(obs) == bits(o_ref) and obs.dtype == o_ref.dtype, where
        assert float(r) == float(r_ref) and bits(np.float64(r)) == bits(np.float64(r_ref)), where
        assert (te, tr) == (te_ref, tr_ref), where
        assert bits(np.asarray(ours.unwrapped.state, dtype=np.float64)) == bits(
            np.asarray(ref.unwrapped.state, dtype=np.float64)
        ), where
        if te or tr:
            seen["terminated" if te else "truncated"] += 1
            seen["episodes"] += 1
            again = None if seen["episodes"] % 2 else seed + seen["episodes"]
            obs, _ = ours.reset(seed=again)
            o_ref, _ = ref.reset(seed=again)
            assert bits(obs) == bits(o_ref), f"{where}: reset"
    return seen


@pytest.mark.parametrize("seed", SEEDS)
def test_pendulum_steps_as_gymnasiums_bit_for_bit(seed):
    seen = lockstep(gym.make("polebench/Pendulum-v1"), gym.make("Pendulum-v1"), lambda rng, _: pendulum_action(rng), 450, seed)
    assert seen["truncated"] == 2 and seen["terminated"] == 0, seen


def test_pendulum_with_another_gravity_steps_as_gymnasiums():
    """gymnasium's `g` argument, single and vector."""
    action = lambda rng, _: pendulum_action(rng)  # noqa: E731
    lockstep(gym.make("polebench/Pendulum-v1", g=9.81), gym.make("Pendulum-v1", g=9.81), action, 250, 3)
    rows = lambda rng, _: np.stack([pendulum_action(rng) for _ in range(3)])  # noqa: E731
    vector_lockstep("polebench/Pendulum-v1", "Pendulum-v1", 3, 120, rows, g=9.81, max_episode_steps=50)
    assert polebench.PendulumEnv(g=9.81).g == 9.81


def test_pendulum_from_the_speed_limit_and_the_wrap():
    """Starts written into the state (gymnasium allows it): at ±8 rad/s, and on both sides of ±π."""
    starts = [[0.3, 8.0], [-0.3, -8.0], [np.pi, 0.0], [-np.pi, 0.0], [np.nextafter(np.pi, 4), 7.9], [-np.pi - 1e-12, -8.0]]
    for k, s in enumerate(starts):
        ours, ref = gym.make("polebench/Pendulum-v1"), gym.make("Pendulum-v1")
        ours.reset(seed=k)
        ref.reset(seed=k)
        ours.unwrapped.state = np.array(s)
        ref.unwrapped.state = np.array(s)
        rng = np.random.default_rng(k)
        for t in range(120):
            a = pendulum_action(rng)
            out, out_ref = ours.step(a), ref.step(a)
            assert bits(out[0]) == bits(out_ref[0]) and out[1] == out_ref[1], f"start {s} step {t}"
            assert bits(ours.unwrapped.state) == bits(ref.unwrapped.state), f"start {s} step {t}"


@pytest.mark.parametrize("seed", SEEDS)
def test_acrobot_steps_as_gymnasiums_bit_for_bit(seed):
    seen = lockstep(gym.make("polebench/Acrobot-v1"), gym.make("Acrobot-v1"), acrobot_action, 1500, seed)
    assert seen["terminated"] >= 3, seen


def test_acrobot_reset_observation_is_gymnasiums_float32_trig():
    """Seeds 0..9999: every reset observation equals gymnasium's, including the starts where
    numpy's float32 cos/sin of the float32 state differ from the C library's float64 ones rounded
    (what the Rust plant's own observation of the same state gives)."""
    ours, ref = polebench.AcrobotEnv(), GymAcrobot()
    model = _core.PlantModel("acrobot")
    libm_differs = 0
    for seed in range(10_000):
        obs, _ = ours.reset(seed=seed)
        o_ref, _ = ref.reset(seed=seed)
        assert bits(obs) == bits(o_ref), f"seed {seed}"
        assert ours.state.dtype == np.float32 and bits(ours.state) == bits(ref.state), f"seed {seed}"
        libm_differs += int(np.sum(model.observe(ours.state) != o_ref))
    # The reason the start's observation is computed in numpy (the fixture counts the same).
    recorded = json.loads((FIXTURES / "acrobot_v1_trajectories.json").read_text())["meta"]
    assert libm_differs == recorded["reset_obs_trig_float32_vs_libm_rounded_mismatches_over_seeds_0_to_9999"]
    assert libm_differs > 0


def hexes(values) -> np.ndarray:
    return np.array([float.fromhex(v["hex"]) for v in values])


def test_recorded_pendulum_trajectories():
    """tests/fixtures/pendulum_v1_trajectories.json, every case, through PendulumEnv."""
    cases = json.loads((FIXTURES / "pendulum_v1_trajectories.json").read_text())["cases"]
    for case in cases:
        env = polebench.PendulumEnv(max_episode_steps=None)
        if "reset_seed" in case:
            obs, _ = env.reset(seed=int(case["reset_seed"]))
            assert obs.tolist() == [float(np.float32(v)) for v in case["reset_obs_float32"]], case["name"]
            assert bits(env.state) == bits(hexes(case["init_state"])), case["name"]
        else:
            env.reset(seed=0)
            env.state = hexes(case["init_state"])
        for t, a in enumerate(case["actions_float32"]):
            obs, r, _, _, _ = env.step(np.array([np.float32(a)]))
            where = f"{case['name']} step {t}"
            assert bits(env.state) == bits(hexes(case["states_after_step"][t])), where
            assert bits(obs) == bits(np.array(case["obs_float32"][t], dtype=np.float32)), where
            assert r == float.fromhex(case["rewards"][t]["hex"]), where
    assert len(cases) >= 20


def test_recorded_acrobot_trajectories():
    """tests/fixtures/acrobot_v1_trajectories.json, every case, through AcrobotEnv."""
    cases = json.loads((FIXTURES / "acrobot_v1_trajectories.json").read_text())["cases"]
    for case in cases:
        env = polebench.AcrobotEnv(max_episode_steps=None)
        if "reset" in case:
            obs, _ = env.reset(seed=case["reset"]["seed"])
            assert obs.tolist() == [float(v) for v in case["reset"]["obs_float32_repr"]], case["name"]
        else:
            env.reset(seed=0)
            env.state = hexes(case["init_state"])
        assert bits(np.asarray(env.state, dtype=np.float64)) == bits(hexes(case["init_state"])), case["name"]
        for t, a in enumerate(case["actions"]):
            obs, r, te, _, _ = env.step(a)
            where = f"{case['name']} step {t}"
            assert bits(env.state) == bits(hexes(case["states_after_step"][t])), where
            assert obs.tolist() == [float(v) for v in case["obs_float32_repr"][t]], where
            assert (r, te) == (case["rewards"][t], case["terminated_flag"][t]), where
    assert len(cases) >= 10


# --- vector environments against SyncVectorEnv -------------------------------------------------


def vector_lockstep(plant_id: str, ref_id: str, n: int, steps: int, action, mode=AutoresetMode.NEXT_STEP, **kwargs) -> dict:
    ours = gym.make_vec(plant_id, n, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    ref = SyncVectorEnv([lambda: gym.make(ref_id, **kwargs) for _ in range(n)], autoreset_mode=mode)
    assert ours.metadata["autoreset_mode"] == mode
    assert ours.single_observation_space == ref.single_observation_space
    assert ours.single_action_space == ref.single_action_space
    assert ours.action_space == ref.action_space and ours.observation_space == ref.observation_space
    obs, _ = ours.reset(seed=11)
    o_ref, _ = ref.reset(seed=11)
    assert bits(obs) == bits(o_ref)
    rng = np.random.default_rng(5)
    seen = {"terminated": 0, "truncated": 0, "autoreset steps": 0}
    for t in range(steps):
        if t == steps // 2:
            # A partial reset with one seed per environment, in the middle of episodes.
            mask = np.arange(n) % 2 == 1
            seeds = [100 + i if mask[i] else None for i in range(n)]
            obs, _ = ours.reset(seed=seeds, options={"reset_mask": mask})
            o_ref, _ = ref.reset(seed=seeds, options={"reset_mask": mask})
            assert bits(obs) == bits(o_ref), f"step {t}: partial reset"
        a = action(rng, obs)
        obs, r, te, tr, info = ours.step(a)
        o_ref, r_ref, te_ref, tr_ref, info_ref = ref.step(a)
        assert bits(obs) == bits(o_ref) and obs.dtype == o_ref.dtype, f"step {t}"
        assert bits(r) == bits(r_ref) and r.dtype == r_ref.dtype, f"step {t}"
        assert bits(te) == bits(te_ref) and bits(tr) == bits(tr_ref), f"step {t}"
        assert_same_infos(info, info_ref)
        states = np.stack([np.asarray(e.unwrapped.state, dtype=np.float64) for e in ref.envs])
        assert bits(ours.states()) == bits(states), f"step {t}"
        seen["terminated"] += int(te.sum())
        seen["truncated"] += int(tr.sum())
        seen["autoreset steps"] += int(((r == 0) & ~te).sum()) if plant_id.endswith("Acrobot-v1") else 0
        seen["final_obs"] = seen.get("final_obs", 0) + int(info.get("_final_obs", np.zeros(n, dtype=bool)).sum())
    return seen


MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP]


@pytest.mark.parametrize("mode", MODES)
def test_vector_pendulum_equals_sync_vector_env(mode):
    rows = lambda rng, _: np.stack([pendulum_action(rng) for _ in range(5)])  # noqa: E731
    seen = vector_lockstep("polebench/Pendulum-v1", "Pendulum-v1", 5, 400, rows, mode, max_episode_steps=60)
    assert seen["truncated"] >= 25, seen
    assert seen["final_obs"] == (seen["truncated"] if mode == AutoresetMode.SAME_STEP else 0), seen


@pytest.mark.parametrize("mode", MODES)
def test_vector_acrobot_equals_sync_vector_env_through_autoresets(mode):
    def rows(rng, obs):
        # Even environments pump (and reach the goal), odd ones act at random (and are truncated).
        pump = np.where(obs[:, 4] > 0, 0, 2)
        pumping = (np.arange(len(obs)) % 2 == 0) & (rng.random(len(obs)) < 0.8)
        return np.where(pumping, pump, rng.integers(0, 3, len(obs)))

    seen = vector_lockstep("polebench/Acrobot-v1", "Acrobot-v1", 6, 700, rows, mode, max_episode_steps=150)
    assert seen["terminated"] >= 10 and seen["truncated"] >= 3, seen
    if mode == AutoresetMode.NEXT_STEP:
        assert seen["autoreset steps"] >= 10, seen
    else:
        assert seen["autoreset steps"] == 0 and seen["final_obs"] == seen["terminated"] + seen["truncated"], seen


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("continuous", [False, True])
def test_vector_double_cartpole_equals_sync_vector_env_of_its_single_env(continuous, mode):
    if continuous:
        action = lambda rng, obs: rng.uniform(-12, 12, size=(len(obs), 1)).astype(np.float32)  # noqa: E731
    else:
        action = lambda rng, obs: rng.integers(0, 2, len(obs))  # noqa: E731
    seen = vector_lockstep(
        "polebench/DoubleCartPole-v0", "polebench/DoubleCartPole-v0", 4, 300, action, mode, continuous=continuous
    )
    assert seen["terminated"] >= 10, seen


def test_vector_env_is_one_plant_step_per_environment():
    """A vector environment of 3 stepped from given starts equals three PlantModel steps."""
    env = polebench.VectorPendulum(3)
    env.reset(seed=[3, 4, 5])
    s0 = env.states()
    a = np.array([[0.5], [-7.0], [2.0]], dtype=np.float32)
    obs, r, _, _, _ = env.step(a)
    model = _core.PlantModel("pendulum")
    for i in range(3):
        s, o, reward, _ = model.step(s0[i], float(a[i, 0]))
        assert bits(o) == bits(obs[i]) and reward == r[i] and bits(s) == bits(env.states()[i])


# --- check_env ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "env_id,kwargs",
    [
        ("polebench/Acrobot-v1", {}),
        ("polebench/Pendulum-v1", {}),
        ("polebench/DoubleCartPole-v0", {}),
        ("polebench/DoubleCartPole-v0", {"continuous": True}),
    ],
)
def test_check_env_passes(env_id, kwargs):
    """No error, and no warning but those gymnasium's counterpart gets too (Pendulum-v1's box is
    not normalised; CartPole-v1's speeds are unbounded, as the double cart-pole's are)."""
    counterpart = {
        "polebench/Acrobot-v1": "Acrobot-v1",
        "polebench/Pendulum-v1": "Pendulum-v1",
        "polebench/DoubleCartPole-v0": "CartPole-v1",
    }[env_id]

    def warned(env) -> set:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env, skip_render_check=True)
        return {str(w.message) for w in caught}

    allowed = warned(gym.make(counterpart).unwrapped)
    if kwargs.get("continuous"):
        allowed |= warned(gym.make("Pendulum-v1").unwrapped)
    assert warned(gym.make(env_id, **kwargs).unwrapped) <= allowed


def test_registered_ids_and_limits():
    for env_id, steps, threshold in [
        ("polebench/Pendulum-v1", 200, None),
        ("polebench/Acrobot-v1", 500, -100.0),
        ("polebench/DoubleCartPole-v0", 500, None),
    ]:
        spec = gym.spec(env_id)
        assert (spec.max_episode_steps, spec.reward_threshold) == (steps, threshold), env_id
    env = gym.make("polebench/DoubleCartPole-v0")
    env.reset(seed=0)
    for t in range(1, 501):
        _, r, te, tr, _ = env.step(1)
        if te:
            break
    # Pushing one way ends the episode by termination, long before the clock.
    assert te and not tr and r == 1.0 and t < 100


# --- bad input ---------------------------------------------------------------------------------


def started(env):
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(
    "make,action,error",
    [
        (polebench.PendulumEnv, np.array([np.nan], dtype=np.float32), ValueError),
        (polebench.PendulumEnv, np.array([1.0, 2.0]), ValueError),
        (polebench.PendulumEnv, np.float32(1.0), ValueError),
        (polebench.PendulumEnv, "1.0", TypeError),
        (polebench.PendulumEnv, None, TypeError),
        (polebench.PendulumEnv, np.array([True]), TypeError),
        (polebench.AcrobotEnv, 3, ValueError),
        (polebench.AcrobotEnv, -1, ValueError),
        (polebench.AcrobotEnv, 1.0, ValueError),
        (polebench.AcrobotEnv, np.array([1]), ValueError),
        (polebench.DoubleCartPoleEnv, 2, ValueError),
        (lambda: polebench.DoubleCartPoleEnv(continuous=True), np.array([np.nan]), ValueError),
        (lambda: polebench.DoubleCartPoleEnv(continuous=True), 1, ValueError),
    ],
)
def test_bad_actions_name_the_action_and_change_nothing(make, action, error):
    env = started(make())
    before = np.array(env.state, copy=True)
    with pytest.raises(error, match="invalid action"):
        env.step(action)
    assert bits(env.state) == bits(before)


@pytest.mark.parametrize(
    "make,actions,error,match",
    [
        (lambda: polebench.VectorPendulum(3), np.array([[0.0], [np.nan], [1.0]]), ValueError, "nan for environment 1"),
        (lambda: polebench.VectorPendulum(3), np.zeros(3), ValueError, r"shape \(3,\)"),
        (lambda: polebench.VectorPendulum(3), np.zeros((3, 1), dtype=bool), TypeError, "dtype bool"),
        (lambda: polebench.VectorPendulum(3), [["a"], ["b"], ["c"]], TypeError, "actions"),
        (lambda: polebench.VectorAcrobot(3), np.array([0, 3, 1]), ValueError, r"3 for environment 1 \(expected 0, 1 or 2\)"),
        (lambda: polebench.VectorAcrobot(3), np.array([0, 1]), ValueError, "actions"),
        (lambda: polebench.VectorAcrobot(3), np.array([0.0, 1.0, 2.0]), ValueError, "dtype float64"),
        (lambda: polebench.VectorAcrobot(3), np.array([True, False, True]), ValueError, "Acrobot-v1's action space refuses numpy bools"),
        (lambda: polebench.VectorDoubleCartPole(3), np.array([0, 2, 1]), ValueError, r"2 for environment 1 \(expected 0 or 1\)"),
        (lambda: polebench.VectorDoubleCartPole(3, continuous=True), np.full((3, 1), np.nan), ValueError, "nan for environment 0"),
    ],
)
def test_bad_vector_actions_name_the_argument_and_change_nothing(make, actions, error, match):
    env = started(make())
    before = env.states().copy()
    with pytest.raises(error, match=match):
        env.step(actions)
    assert bits(env.states()) == bits(before)


def test_bad_constructor_and_reset_arguments_name_themselves():
    with pytest.raises(ValueError, match=r"invalid plant: 'pendulm' \(expected one of cartpole, pendulum, acrobot, double-cartpole\)"):
        _core.PlantBatch("pendulm", 2)
    with pytest.raises(ValueError, match="cartpole"):
        _core.PlantModel("cartpole")
    with pytest.raises(ValueError, match="invalid continuous"):
        _core.PlantModel("acrobot", True)
    with pytest.raises((TypeError, ValueError), match="num_envs"):
        polebench.VectorAcrobot(0)
    with pytest.raises(TypeError, match="num_envs"):
        polebench.VectorAcrobot(True)
    with pytest.raises(ValueError, match="max_episode_steps"):
        polebench.VectorPendulum(2, max_episode_steps=0)
    with pytest.raises(ValueError, match="max_episode_steps"):
        polebench.PendulumEnv(max_episode_steps=-5)
    with pytest.raises(ValueError, match="autoreset_mode"):
        polebench.VectorAcrobot(2, autoreset_mode=AutoresetMode.DISABLED)
    with pytest.raises(ValueError, match="autoreset mode"):
        _core.PlantBatch("acrobot", 2, autoreset="Sometimes")
    with pytest.raises(TypeError, match="continuous"):
        polebench.DoubleCartPoleEnv(continuous="yes")
    with pytest.raises(ValueError, match="render_mode"):
        polebench.DoubleCartPoleEnv(render_mode="human")
    with pytest.raises(ValueError, match=r"x_init"):
        polebench.PendulumEnv().reset(options={"x_init": "wide"})
    with pytest.raises(ValueError, match=r"x_init"):
        polebench.VectorPendulum(2).reset(options={"x_init": "wide"})
    with pytest.raises(ValueError, match=r"options\['low'\]"):
        polebench.VectorAcrobot(2).reset(options={"low": 0.2, "high": 0.1})
    with pytest.raises(OverflowError):
        polebench.VectorPendulum(2).reset(options={"x_init": np.inf})
    with pytest.raises((TypeError, ValueError), match="seed"):
        polebench.VectorAcrobot(2).reset(seed=-1)
    with pytest.raises(ValueError, match="reset_mask"):
        polebench.VectorAcrobot(2).reset(options={"reset_mask": np.zeros(3, dtype=bool)})


def test_stepping_before_reset_is_refused():
    with pytest.raises(gym.error.ResetNeeded):
        polebench.AcrobotEnv().step(0)
    with pytest.raises(ValueError, match="environment 0 has not been reset"):
        polebench.VectorPendulum(2).step(np.zeros((2, 1), dtype=np.float32))


def test_bad_reset_options_fail_as_gymnasiums_do():
    """Each refused option is refused by gymnasium's own environment with the same exception type."""

    def raised(call):
        try:
            call()
        except Exception as e:  # noqa: BLE001
            return type(e)
        return None

    for ours, ref, options in [
        (polebench.PendulumEnv(), gym.make("Pendulum-v1").unwrapped, {"x_init": "wide"}),
        (polebench.PendulumEnv(), gym.make("Pendulum-v1").unwrapped, {"y_init": np.inf}),
        (polebench.AcrobotEnv(), GymAcrobot(), {"low": 0.3, "high": -0.3}),
        (polebench.AcrobotEnv(), GymAcrobot(), {"low": "a"}),
    ]:
        expected = raised(lambda: ref.reset(seed=0, options=dict(options)))
        assert expected is not None and raised(lambda: ours.reset(seed=0, options=dict(options))) is expected, options


def test_vector_acrobot_starts_are_observed_as_gymnasium_observes_them():
    """10 000 environments: the observations at reset and at the autoreset after a one-step
    episode equal gymnasium's for seeds 0..9999 (its first and second reset draws), where the
    Rust plant's own observation of the same starts differs in some components."""
    n = 10_000
    env = polebench.VectorAcrobot(n, max_episode_steps=1)
    obs, _ = env.reset(seed=0)
    env.step(np.ones(n, dtype=np.int64))  # every episode is truncated
    again, r, te, tr, _ = env.step(np.ones(n, dtype=np.int64))  # every environment autoresets
    assert not (r.any() or te.any() or tr.any())
    ref = GymAcrobot()
    first, second = [], []
    for i in range(n):
        first.append(ref.reset(seed=i)[0])
        second.append(ref.reset()[0])
    assert bits(obs) == bits(np.stack(first)) and bits(again) == bits(np.stack(second))
    raw = _core.PlantBatch("acrobot", n)
    assert int(np.sum(raw.reset(seed=0) != np.stack(first))) > 0


@pytest.mark.parametrize(
    "vector_id,ref_id,options",
    [
        ("polebench/Pendulum-v1", "Pendulum-v1", {"x_init": 0.5, "y_init": 3.0}),
        ("polebench/Pendulum-v1", "Pendulum-v1", {"y_init": 0}),
        ("polebench/Acrobot-v1", "Acrobot-v1", {"low": -0.5, "high": 0.25}),
        ("polebench/DoubleCartPole-v0", "polebench/DoubleCartPole-v0", {"low": -0.2, "high": 0.2}),
    ],
)
def test_vector_reset_options_draw_what_sync_vector_env_draws(vector_id, ref_id, options):
    n = 4
    ours = gym.make_vec(vector_id, n, vectorization_mode="vector_entry_point")
    ref = SyncVectorEnv([lambda: gym.make(ref_id) for _ in range(n)])
    # Seeded, then unseeded: the generators go on from the seeded draws.
    for seed in [9, None]:
        obs, _ = ours.reset(seed=seed, options=dict(options))
        o_ref, _ = ref.reset(seed=seed, options=dict(options))
        assert bits(obs) == bits(o_ref), seed
        states = np.stack([np.asarray(e.unwrapped.state, dtype=np.float64) for e in ref.envs])
        assert bits(ours.states()) == bits(states), seed


def test_double_cartpole_steps_after_termination_earn_nothing_with_a_warning():
    env = polebench.DoubleCartPoleEnv()
    env.reset(seed=0)
    while not env.step(1)[2]:
        pass
    with pytest.warns(UserWarning, match="after the episode terminated"):
        _, r, te, _, _ = env.step(1)
    assert r == 0.0 and te


def test_gravity_is_pendulums_alone_and_named_when_wrong():
    with pytest.raises(ValueError, match="invalid g: 9.8 for acrobot"):
        _core.PlantModel("acrobot", g=9.8)
    with pytest.raises(ValueError, match="invalid g: NaN"):
        polebench.PendulumEnv(g=float("nan"))
    with pytest.raises(TypeError, match="'g'"):
        polebench.VectorPendulum(2, g="strong")
