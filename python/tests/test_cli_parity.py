"""Same inputs, same bits as the polebench CLI: `polebench lqr --json` and `polebench rollout --json`."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import polebench


def cli_json(binary: str, *args: str) -> dict:
    out = subprocess.run([binary, *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("q, r", [((1, 1, 1, 1), 1.0), ((1, 1, 10, 1), 0.5)])
def test_lqr_equals_cli(polebench_bin, tmp_path, q, r):
    cli = cli_json(polebench_bin, "lqr", "--q", ",".join(map(str, q)), "--r", str(r), "--out", str(tmp_path))
    ours = polebench.lqr(q, r)
    assert ours.K.tolist() == cli["K"]
    assert ours.P.tolist() == cli["P"]
    assert ours.rho == cli["rho"] and ours.sweeps == cli["sweeps"] and ours.converged == cli["converged"]
    assert ours.to_dict()["K"] == cli["K"]


def test_lqr_solves_the_riccati_equation():
    """Independent of polebench's recursion: P satisfies the discrete algebraic Riccati equation
    and K is its gain, checked in numpy with its own linear solve."""
    res = polebench.lqr(np.diag([1.0, 2.0, 3.0, 4.0]), 0.7)
    A, B, P, Q, R = res.Ad, res.Bd.reshape(4, 1), res.P, np.diag([1.0, 2.0, 3.0, 4.0]), 0.7
    S = R + (B.T @ P @ B).item()
    K = np.linalg.solve(np.array([[S]]), B.T @ P @ A).ravel()
    residual = Q + A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(np.array([[S]]), B.T @ P @ A) - P
    assert np.max(np.abs(residual)) / np.max(np.abs(P)) < 1e-9
    assert np.max(np.abs(K - res.K)) / np.max(np.abs(K)) < 1e-9
    assert res.rho == pytest.approx(np.max(np.abs(np.linalg.eigvals(A - B @ res.K[None, :]))), rel=1e-9)


def test_lqr_bad_weights_raise_the_rust_message():
    with pytest.raises(ValueError, match="invalid R weight"):
        polebench.lqr(None, 0.0)
    with pytest.raises(ValueError, match="invalid Q weight: entry 2"):
        polebench.lqr([1, 1, -1, 1])
    with pytest.raises(ValueError, match="diagonal"):
        polebench.lqr(np.ones((4, 4)))
    assert polebench.lqr(np.eye(4) * 2, 2.0).K.tolist() == polebench.lqr([2, 2, 2, 2], 2.0).K.tolist()


def test_rollout_equals_cli(polebench_bin):
    rng = np.random.default_rng(3)
    for _ in range(5):
        s0 = rng.uniform(-0.1, 0.1, 4)
        actions = rng.integers(0, 2, 60).tolist()
        cli = cli_json(
            polebench_bin, "rollout", "--state", ",".join(repr(float(v)) for v in s0),
            "--actions", ",".join(map(str, actions)),
        )
        env = polebench.CartPoleEnv()
        env.reset(options={"state": s0})
        for t, a in enumerate(actions):
            _, _, term, trunc, _ = env.step(a)
            assert env.state.tolist() == cli["states"][t]
            assert (term, trunc) == (cli["terminated"][t], cli["truncated"][t])


@pytest.mark.parametrize("family", ["discrete", "continuous"])
def test_checkpoint_acts_as_the_cli_acts(polebench_bin, tmp_path, family):
    """Same seed, same bits through either front end: a checkpoint the CLI trained (seed 3) gives
    `load_policy` the actions (or forces) that `polebench act --json` gives on the same states."""
    run = subprocess.run(
        [polebench_bin, "train", "--budget", "2048", "--seed", "3", "--family", family,
         "--out", str(tmp_path), "--ignore-load", "--json"],
        check=True, capture_output=True, text=True,
    )
    path = json.loads(run.stdout)["checkpoint"]
    # float32 states, so that both front ends feed the network the same numbers.
    obs = (np.random.default_rng(5).uniform(-1, 1, (300, 4)) * [2.4, 3, 0.21, 3]).astype(np.float32)
    states = tmp_path / "states.json"
    states.write_text(json.dumps(obs.astype(np.float64).tolist()))
    cli = cli_json(polebench_bin, "act", "--policy", path, "--states", str(states))
    ours = polebench.load_policy(path)(obs)
    key = "actions" if family == "discrete" else "forces"
    assert ours.tolist() == cli[key]
