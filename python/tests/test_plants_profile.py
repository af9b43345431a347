"""profile(policy, plant=…) on the further plants against `polebench plants`: a checkpoint the CLI
trained gives its seed's row of plants.json exactly; a Python callable is called once per time
step with the plant's observations and gives deterministic figures; bad settings, unknown plants,
axes the plant lacks and other plants' checkpoints are refused before anything runs."""

from __future__ import annotations

import copy
import json
import math
import subprocess

import numpy as np
import pytest

import polebench
from polebench import PlantProfile, profile

PLANTS = ["pendulum", "acrobot", "double-cartpole"]
OBS_DIM = {"pendulum": 3, "acrobot": 6, "double-cartpole": 6}
SMALL = dict(episodes=4, roa_points=5)


@pytest.fixture(scope="module")
def plants_runs(polebench_bin, tmp_path_factory):
    """plant → (its run directory, its row of plants.json for PPO seed 0), one CLI run per plant."""
    out = {}
    for plant in PLANTS:
        runs = tmp_path_factory.mktemp(plant)
        subprocess.run(
            [polebench_bin, "plants", "--plant", plant, "--seeds", "1", "--episodes", "4", "--roa-points", "5",
             "--ignore-load", "--runs", str(runs)],
            check=True, capture_output=True,
        )
        with open(runs / "plants.json") as f:
            report = json.load(f)
        (entry,) = report["plants"]
        assert entry["plant"] == plant
        out[plant] = (runs, entry["ppo"][0])
    return out


def without_wall_clock(row: dict) -> dict:
    """The row without the one figure that is a timing (the profile's wall seconds)."""
    row = copy.deepcopy(row)
    del row["profile"]["cost"]["wall_s"]
    return row


def checkpoint(runs, plant: str):
    return runs / "plants" / plant / "seed0.safetensors"


@pytest.mark.parametrize("plant", PLANTS)
def test_a_checkpoint_gives_its_rows_figures_exactly(plants_runs, plant):
    runs, row = plants_runs[plant]
    p = profile(checkpoint(runs, plant), plant=plant, **SMALL)
    assert isinstance(p, PlantProfile) and p.plant == plant and p.seed == 0
    assert p.nominal == row["nominal"]
    assert p.map == row["map"]
    assert p.figures == {a["id"]: a["value"] for a in row["profile"]["axes"]}
    assert [a["id"] for a in p.profile["axes"]] == [a["id"] for a in row["profile"]["axes"]]
    assert without_wall_clock(p.to_dict()) == without_wall_clock(row)
    assert json.loads(p.to_json()) == p.to_dict()
    # A str path too, and only the axes asked for, with the same figures.
    some = profile(str(checkpoint(runs, plant)), plant=plant, axes=["delay", "push"], **SMALL)
    assert some.figures == {k: p.figures[k] for k in ("delay", "push")}
    assert some.nominal == row["nominal"] and some.map == row["map"]


def constant(plant: str, calls: list):
    """A policy that always gives one action (no torque, Acrobot-v1's 0 torque, a push to −x),
    recording the shape and dtype of every observation it is handed."""

    def policy(obs):
        calls.append((obs.shape, obs.dtype))
        n = len(obs)
        if plant == "pendulum":
            return np.zeros(n, np.float32)
        return np.full(n, 1 if plant == "acrobot" else 0, np.int64)

    return policy


@pytest.mark.parametrize("plant", PLANTS)
def test_a_callable_is_called_once_per_time_step_and_its_figures_are_deterministic(plant):
    calls: list = []
    policy = constant(plant, calls)
    p = profile(policy, plant=plant, **SMALL)
    assert p.label == repr(policy) == p.map["label"]
    assert all(shape[1] == OBS_DIM[plant] and dtype == np.float32 for shape, dtype in calls)
    assert calls[0][0][0] == SMALL["episodes"], "the nominal episodes arrive in one call"
    # Nominal episodes (one call per step of the longest) plus one call per step of the profile's batch.
    nominal_calls = len(calls) - p.profile["cost"]["batch_calls"]
    assert 1 <= nominal_calls <= 500
    assert p.profile["options"]["chunk"] is None
    assert p.seed is None and p.nominal["episodes"] == 4
    assert 0 <= p.nominal["successes"] <= 4 and math.isfinite(p.nominal["mean"])
    assert p.nominal["min"] <= p.nominal["mean"] <= p.nominal["max"]
    assert 0 <= p.map["surviving_points"] <= 25 and len(p.map["survive"]) == 5
    for a in p.profile["axes"]:
        lo, hi = sorted(a["bracket"])
        assert a["value"] is None or lo <= a["value"] <= hi, a
    again = profile(policy, plant=plant, **SMALL)
    assert without_wall_clock(again.to_dict()) == without_wall_clock(p.to_dict())


def test_a_constant_torque_never_swings_the_pendulum_up():
    """Zero torque leaves Pendulum-v1 swinging from its reset, never settled at the top."""
    p = profile(constant("pendulum", []), plant="pendulum", **SMALL)
    assert p.nominal["successes"] == 0
    assert p.nominal["time_to_goal"]["median"]["kind"] != "exact"


def test_the_cartpole_default_is_todays_profile():
    fast = dict(float64_obs=True, noisy_episodes=4, noisy_iterations=2)
    a = profile(polebench.lqr().bang_bang, **fast)
    b = profile(polebench.lqr().bang_bang, plant="cartpole", **fast)
    assert type(a).__name__ == "Profile" and a.theta_dot == b.theta_dot and a.figures == b.figures


def refused(exc, match, **kwargs):
    calls: list = []
    with pytest.raises(exc, match=match) as e:
        profile(constant(kwargs.get("plant", "pendulum"), calls), **kwargs)
    assert "\n" not in str(e.value)
    assert calls == [], "refused before any episode ran"


def test_bad_settings_unknown_plants_and_missing_axes_are_refused():
    refused(ValueError, r"invalid plant: 'pendulum-v1' \(expected one of cartpole, pendulum, acrobot, double-cartpole\)", plant="pendulum-v1")
    refused(TypeError, "invalid plant", plant=3)
    refused(ValueError, r"invalid axes: 'x_dot0': pendulum has no such axis \(its axes: theta_dot0, theta0, ", plant="pendulum", axes=["delay", "x_dot0"])
    refused(ValueError, r"'masscart_up': acrobot has no such axis \(its axes: theta0, theta20, ", plant="acrobot", axes=["masscart_up"])
    refused(TypeError, "invalid axes", plant="acrobot", axes="delay")
    refused(ValueError, r"invalid axes: \[\]", plant="acrobot", axes=[])
    refused(ValueError, r"invalid episodes: 0 \(need 1\.\.=10000\)", plant="pendulum", episodes=0)
    refused(ValueError, r"invalid episodes: 10001 \(need 1\.\.=10000\)", plant="acrobot", episodes=10001)
    refused(ValueError, r"invalid roa_points: 202 \(need 3\.\.=201\)", plant="double-cartpole", roa_points=202)
    refused(ValueError, r"invalid roa_points: 2 \(need 3\.\.=201\)", plant="pendulum", roa_points=2)
    refused(ValueError, r"invalid noisy_episodes: 0 \(need 1\.\.=2000\)", plant="acrobot", noisy_episodes=0)
    refused(TypeError, "invalid episodes", plant="pendulum", episodes=True)
    refused(ValueError, "invalid noisy_iterations", plant="pendulum", noisy_iterations=4)
    refused(ValueError, "invalid forces: False for pendulum", plant="pendulum", forces=False)
    refused(ValueError, "invalid forces: True for acrobot", plant="acrobot", forces=True)
    refused(ValueError, "invalid episodes: 4 for cartpole", plant="cartpole", episodes=4)
    refused(ValueError, "invalid axes: .* for cartpole", plant="cartpole", axes=["delay"])


def test_wrong_answers_are_refused_naming_the_plants_actions():
    with pytest.raises(ValueError, match="Acrobot-v1's actions, integers 0, 1 or 2"):
        profile(lambda o: np.zeros(len(o)), plant="acrobot", **SMALL)
    with pytest.raises(ValueError, match=r"3 for environment 0 \(expected 0, 1 or 2\)"):
        profile(lambda o: np.full(len(o), 3), plant="acrobot", **SMALL)
    with pytest.raises(ValueError, match="float torques"):
        profile(lambda o: np.zeros(len(o), np.int64), plant="pendulum", **SMALL)
    with pytest.raises(ValueError, match="must be finite"):
        profile(lambda o: np.full(len(o), np.nan), plant="pendulum", **SMALL)
    with pytest.raises(ZeroDivisionError):  # the policy's own exception, as itself
        profile(lambda o: 1 / 0, plant="double-cartpole", **SMALL)
    with pytest.raises(ValueError, match="expected a callable or a checkpoint path"):
        profile(42, plant="acrobot", **SMALL)


def test_another_plants_checkpoint_is_refused_naming_both_plants(plants_runs, polebench_bin, tmp_path):
    subprocess.run(
        [polebench_bin, "train", "--budget", "2048", "--seed", "0", "--out", str(tmp_path), "--ignore-load"],
        check=True, capture_output=True,
    )
    cartpole = tmp_path / "seed0.safetensors"
    with pytest.raises(ValueError, match="a checkpoint trained on cartpole, but this runs on pendulum"):
        profile(polebench.load_policy(cartpole), plant="pendulum", **SMALL)
    with pytest.raises(ValueError, match="a checkpoint trained on cartpole, but this runs on acrobot"):
        profile(cartpole, plant="acrobot", **SMALL)
    with pytest.raises(ValueError, match="a checkpoint trained on double-cartpole, but this runs on cartpole"):
        profile(checkpoint(plants_runs["double-cartpole"][0], "double-cartpole"))
    runs, _ = plants_runs["pendulum"]
    with pytest.raises(ValueError, match="a checkpoint trained on pendulum, but this runs on acrobot"):
        profile(checkpoint(runs, "pendulum"), plant="acrobot", **SMALL)
    runs, _ = plants_runs["acrobot"]
    with pytest.raises(ValueError, match="a checkpoint trained on acrobot, but this runs on double-cartpole"):
        profile(checkpoint(runs, "acrobot"), plant="double-cartpole", **SMALL)
    with pytest.raises(ValueError, match="invalid forces: False for a checkpoint"):
        profile(checkpoint(runs, "acrobot"), plant="acrobot", forces=False, **SMALL)
    with pytest.raises(ValueError, match="invalid float64_obs: True for a checkpoint"):
        profile(str(checkpoint(runs, "acrobot")), plant="acrobot", float64_obs=True, **SMALL)
    with pytest.raises(FileNotFoundError):
        profile(runs / "missing.safetensors", plant="acrobot", **SMALL)


def test_float64_obs_hands_the_policy_the_states():
    """With float64_obs the policy reads the float64 states (Pendulum-v1's [θ, θ̇], the double
    cart-pole's six), not the float32 observation; a policy blind to them gives the same figures."""
    for plant, dim in (("pendulum", 2), ("double-cartpole", 6)):
        calls: list = []
        policy = constant(plant, calls)
        p = profile(policy, plant=plant, float64_obs=True, **SMALL)
        assert {(shape[1], dtype) for shape, dtype in calls} == {(dim, np.dtype(np.float64))}
        q = profile(policy, plant=plant, **SMALL)
        assert (p.nominal, p.map, p.figures) == (q.nominal, q.map, q.figures)
