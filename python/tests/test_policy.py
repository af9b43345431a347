"""load_policy against an independent forward pass in numpy on the checkpoint's own tensors."""

from __future__ import annotations

import json
import struct
import subprocess

import numpy as np
import pytest

import polebench


def train(binary: str, out, *extra: str) -> str:
    run = subprocess.run(
        [binary, "train", "--budget", "2048", "--seed", "3", "--out", str(out), "--ignore-load", "--json", *extra],
        check=True, capture_output=True, text=True,
    )
    return json.loads(run.stdout)["checkpoint"]


def numpy_actor(path: str):
    """The actor's layers read straight from the safetensors file (8-byte header length, JSON
    header, little-endian f32 data)."""
    raw = open(path, "rb").read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8 : 8 + n])
    data = raw[8 + n :]

    def tensor(name):
        h = header[name]
        a, b = h["data_offsets"]
        return np.frombuffer(data[a:b], dtype="<f4").reshape(h["shape"])

    layers = []
    while f"actor.{len(layers)}.weight" in header:
        layers.append((tensor(f"actor.{len(layers)}.weight"), tensor(f"actor.{len(layers)}.bias")))
    return layers


def forward(layers, obs):
    x = obs.astype(np.float64)
    for k, (w, b) in enumerate(layers):
        x = x @ w.astype(np.float64).T + b
        if k < len(layers) - 1:
            x = np.tanh(x)
    return x


def test_discrete_checkpoint_matches_numpy(polebench_bin, tmp_path):
    path = train(polebench_bin, tmp_path)
    policy = polebench.load_policy(path)
    assert policy.discrete and policy.action_spec == "categorical(2)" and policy.seed == 3
    obs = (np.random.default_rng(0).uniform(-1, 1, (20000, 4)) * [2.4, 3, 0.21, 3]).astype(np.float32)
    actions = policy(obs)
    assert actions.dtype == np.int64 and actions.shape == (20000,)
    logits = forward(numpy_actor(path), obs)
    clear = np.abs(logits[:, 1] - logits[:, 0]) > 1e-4  # away from ties (the Rust tanh is f32)
    assert clear.mean() > 0.99
    assert np.array_equal(actions[clear], np.argmax(logits[clear], axis=1))
    # float64 input is cast to float32, as the policy sees it.
    assert np.array_equal(policy(obs.astype(np.float64)), actions)


def test_continuous_checkpoint_gives_forces(polebench_bin, tmp_path):
    path = train(polebench_bin, tmp_path, "--family", "continuous")
    policy = polebench.load_policy(path)
    assert not policy.discrete
    obs = (np.random.default_rng(1).uniform(-1, 1, (5000, 4)) * [2.4, 3, 0.21, 3]).astype(np.float32)
    forces = policy(obs)
    mean = forward(numpy_actor(path), obs)[:, 0]
    assert forces.dtype == np.float64
    np.testing.assert_allclose(forces, 10.0 * np.clip(mean, -1, 1), rtol=1e-4, atol=1e-4)


def test_bad_files_raise_python_errors(tmp_path):
    missing = tmp_path / "nope.safetensors"
    with pytest.raises(FileNotFoundError, match="nope.safetensors"):
        polebench.load_policy(missing)
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="junk.safetensors: not a valid safetensors file"):
        polebench.load_policy(str(junk))


def test_bad_observations_raise(polebench_bin, tmp_path):
    policy = polebench.load_policy(train(polebench_bin, tmp_path))
    with pytest.raises(ValueError, match="expected \\(n, 4\\)"):
        policy(np.zeros((3, 5), dtype=np.float32))
