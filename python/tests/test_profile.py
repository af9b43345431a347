"""profile() against `polebench compare --json` on the same controllers: the LQR law written in
Python, and a checkpoint trained by the CLI."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import polebench
from polebench.profile import profile


@pytest.fixture(scope="module")
def compared(polebench_bin, tmp_path_factory):
    """A one-checkpoint run directory and `polebench compare --json` on it."""
    runs = tmp_path_factory.mktemp("runs")
    ckpt_dir = runs / "study" / "discrete" / "baseline"
    ckpt_dir.mkdir(parents=True)
    subprocess.run(
        [polebench_bin, "train", "--budget", "8192", "--seed", "3", "--out", str(ckpt_dir), "--ignore-load"],
        check=True, capture_output=True,
    )
    out = subprocess.run(
        [polebench_bin, "compare", "--runs", str(runs), "--seeds", "3", "--json"],
        check=True, capture_output=True, text=True,
    )
    return ckpt_dir / "seed3.safetensors", json.loads(out.stdout)


def survive_map(p) -> list:
    return ["".join("1" if v else "0" for v in row) for row in p.roa]


def test_lqr_in_python_gives_the_clis_figures(compared):
    _, cli = compared
    crit = cli["critical"]
    ours = profile(polebench.lqr().bang_bang, float64_obs=True)
    assert ours.theta_dot.critical == crit["theta_dot"]["lqr"]["critical"]  # 2.169320341729921
    assert ours.x_dot.critical == crit["x_dot"]["lqr"]["critical"]
    assert [ours.widened_failures[row["width"]] for row in cli["widened"]] == [row["lqr"] for row in cli["widened"]]
    assert survive_map(ours) == cli["roa"]["lqr"]["survive"]
    assert ours.roa_area == pytest.approx(cli["roa"]["lqr"]["area"], rel=1e-12)
    assert ours.roa_values.tolist() == cli["roa"]["xs"] == cli["roa"]["ys"]
    # On float32 observations the law sees a rounded state: the same critical value to ~1e-12.
    f32 = profile(polebench.lqr().bang_bang)
    assert abs(f32.theta_dot.critical - ours.theta_dot.critical) < 1e-9


def test_checkpoint_profile_equals_compare(compared):
    path, cli = compared
    crit = cli["critical"]
    for p in (profile(str(path)), profile(polebench.load_policy(path))):
        assert p.theta_dot.critical == crit["theta_dot"]["ppo"][0]["critical"]
        assert p.x_dot.critical == crit["x_dot"]["ppo"][0]["critical"]
        assert [p.widened_failures[row["width"]] for row in cli["widened"]] == [row["ppo"][0] for row in cli["widened"]]
        assert survive_map(p) == cli["roa"]["ppo"][0]["survive"]
    d = p.to_dict()
    assert d["critical_theta_dot0"] == crit["theta_dot"]["ppo"][0]["critical"]
    assert json.loads(json.dumps(d)) == d


def test_batched_calls_and_bad_policies():
    calls = []

    def lqr_counting(obs):
        calls.append(len(obs))
        return polebench.lqr().bang_bang(obs)

    ok, steps = polebench._core.episodes(lqr_counting, np.array([[0, 0, 0, 0.5], [0, 0, 0, 3.9]], dtype=float))
    assert ok.tolist() == [True, False] and steps[0] == 500
    # One call per time step with every live episode: 2 while both live, then 1.
    assert calls[0] == 2 and calls[-1] == 1 and len(calls) == 500
    with pytest.raises(ValueError, match="policy output"):
        polebench._core.episodes(lambda o: np.zeros((len(o), 2)), np.zeros((3, 4)))
    with pytest.raises(ValueError, match="2 for environment"):
        polebench._core.episodes(lambda o: np.full(len(o), 2), np.zeros((3, 4)))
    with pytest.raises(ValueError, match="must be finite"):  # a force policy's NaN force
        polebench._core.episodes(lambda o: np.full(len(o), np.nan), np.zeros((3, 4)), 500, False, True)
    with pytest.raises(ZeroDivisionError):
        polebench._core.episodes(lambda o: 1 / 0, np.zeros((1, 4)))
    with pytest.raises(ValueError, match="invalid policy"):
        profile(42)


def _axes(p) -> dict:
    return {a["id"]: (a["verdict"], a["value"], a["survived"], a["failed"]) for a in p["axes"]}


def test_robustness_profile_runs_on_the_core_and_equals_compare(compared):
    path, cli = compared
    lqr = profile(polebench.lqr().bang_bang, float64_obs=True)
    assert lqr.figures["theta_dot0"] == cli["critical"]["theta_dot"]["lqr"]["critical"]  # 2.169320341729921
    assert _axes(lqr.robustness) == _axes(cli["profile"]["lqr"])
    assert lqr.robustness["roa"]["surviving_points"] == cli["roa"]["lqr"]["surviving_points"]
    assert lqr.robustness["format"] == "polebench-profile-1"
    ids = set(lqr.figures)
    assert {"length_up", "masscart_down", "gravity_up", "force_fraction", "delay", "noise_sigma", "push"} <= ids
    assert all(a["protocol"] for a in lqr.robustness["axes"])
    ckpt = profile(str(path))
    assert _axes(ckpt.robustness) == _axes(cli["profile"]["ppo"][0])


def test_robustness_calls_the_policy_once_per_step():
    sizes = []

    def counting(obs):
        sizes.append(len(obs))
        return polebench.lqr().bang_bang(obs)

    prof = json.loads(polebench._core.robustness(counting, True, 20, 3))
    assert len(sizes) == prof["cost"]["batch_calls"] and sum(sizes) == prof["cost"]["steps"]
    # The first round runs both ends of every axis together: far more than one episode per call.
    assert max(sizes) >= 2 * 20
    with pytest.raises(ZeroDivisionError):
        polebench._core.robustness(lambda o: 1 / 0)
