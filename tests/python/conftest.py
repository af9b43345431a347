"""Shared helpers: the polebench binary, onnxruntime sessions, the state sampler."""

import json
import os
import subprocess

import numpy as np
import onnxruntime as ort
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIXTURES = os.path.join(ROOT, "tests", "fixtures")
# The box the fixtures' states come from: CartPole-v1's non-terminal region and the
# velocities its episodes reach.
HALF_WIDTH = np.array([2.4, 3.0, 0.21, 3.5])


def polebench_bin() -> str:
    return os.environ.get("POLEBENCH_BIN", os.path.join(ROOT, "target", "release", "polebench"))


def run_polebench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([polebench_bin(), *args], capture_output=True, text=True)


def states(n: int, seed: int) -> np.ndarray:
    """n float32 states, uniform in the box, from numpy's default_rng(seed)."""
    return np.random.default_rng(seed).uniform(-HALF_WIDTH, HALF_WIDTH, size=(n, 4)).astype(np.float32)


def session(path: str) -> ort.InferenceSession:
    """Single-threaded onnxruntime on the CPU, so runs are repeatable."""
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    return ort.InferenceSession(path, sess_options=opts, providers=["CPUExecutionProvider"])


def ort_outputs(path: str, obs: np.ndarray) -> np.ndarray:
    sess = session(path)
    name = sess.get_inputs()[0].name
    return sess.run(None, {name: np.asarray(obs, dtype=np.float32)})[0]


def polebench_act(policy: str, obs: np.ndarray, tmp_path) -> dict:
    """`polebench act --json` on the states (float32 values written exactly as float64)."""
    path = tmp_path / "states.json"
    path.write_text(json.dumps(np.asarray(obs, dtype=np.float32).astype(np.float64).tolist()))
    done = run_polebench("act", "--policy", policy, "--states", str(path), "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    out["outputs"] = np.asarray(out["outputs"], dtype=np.float32)
    return out


@pytest.fixture(scope="session", autouse=True)
def binary_exists():
    if not os.path.exists(polebench_bin()):
        pytest.fail(f"{polebench_bin()} missing: build it with `cargo build --release` (run.sh does)")
