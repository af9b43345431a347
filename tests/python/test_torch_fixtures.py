"""A file exported from PyTorch gives the same actions in onnxruntime and in polebench.

The three fixtures (tests/fixtures/onnx_torch_*.onnx, made by zoo/make_fixtures.py with
torch.onnx) are run on 100 000 states from numpy's default_rng(SEED) by onnxruntime here and by
`polebench act` (tract); the argmax actions must be identical on every state and the raw outputs
agree within TOL. The VecNormalize fixture is fed SB3's normalisation (written out in numpy from
the file's metadata) on the onnxruntime side; polebench applies it from the same metadata.
"""

import json
import os

import numpy as np
import onnx

from conftest import FIXTURES, ort_outputs, polebench_act, states

N = 100_000
SEED = 20240613
# Two float32 runtimes summing 64-term dot products in different orders, through tanh
# implementations of their own: differences of a few 1e-7 are expected; 1e-5 is the bound.
TOL = 1e-5


def report(name: str, diff: float, extra: str = "") -> None:
    print(f"\n{name}: {N} states, max |onnxruntime - polebench| = {diff:.3e} (tolerance {TOL:g}){extra}")


def vecnormalize(obs: np.ndarray, meta: dict) -> np.ndarray:
    """SB3 VecNormalize.normalize_obs on float32 obs with float64 statistics, then float32."""
    mean = np.array(json.loads(meta["obs_mean"]), dtype=np.float64)
    var = np.array(json.loads(meta["obs_var"]), dtype=np.float64)
    clip, eps = json.loads(meta["clip_obs"]), json.loads(meta["epsilon"])
    return np.clip((obs - mean) / np.sqrt(var + eps), -clip, clip).astype(np.float32)


def check_discrete(name: str, obs_for_ort, tmp_path) -> None:
    path = os.path.join(FIXTURES, f"{name}.onnx")
    obs = states(N, SEED)
    ort_out = ort_outputs(path, obs_for_ort(path, obs))
    ours = polebench_act(path, obs, tmp_path)
    assert ours["readout"] == "logits"
    ort_actions = ort_out.argmax(axis=1)  # numpy's argmax also keeps the first maximum
    mismatches = int(np.sum(ort_actions != np.asarray(ours["actions"])))
    diff = float(np.max(np.abs(ort_out - ours["outputs"])))
    margin = float(np.min(np.abs(ort_out[:, 0] - ort_out[:, 1])))
    report(name, diff, f", {mismatches} action mismatches, smallest logit margin {margin:.2e}")
    assert mismatches == 0
    assert diff < TOL


def test_torch_policy_same_actions(tmp_path):
    check_discrete("onnx_torch_policy", lambda path, obs: obs, tmp_path)


def test_torch_vecnormalize_same_actions(tmp_path):
    def normalised(path, obs):
        meta = {p.key: p.value for p in onnx.load(path).metadata_props}
        return vecnormalize(obs, meta)

    check_discrete("onnx_torch_vecnormalize", normalised, tmp_path)


def test_torch_continuous_same_forces(tmp_path):
    path = os.path.join(FIXTURES, "onnx_torch_continuous.onnx")
    obs = states(N, SEED)
    ort_out = ort_outputs(path, obs)
    ours = polebench_act(path, obs, tmp_path)
    assert ours["readout"] == "action"
    diff = float(np.max(np.abs(ort_out - ours["outputs"])))
    force = 10.0 * np.clip(ort_out[:, 0].astype(np.float64), -1.0, 1.0)
    force_diff = float(np.max(np.abs(force - np.asarray(ours["forces"]))))
    saturated = int(np.sum(np.abs(ort_out) > 1.0))
    report("onnx_torch_continuous", diff, f", max |force difference| = {force_diff:.3e} N, {saturated} saturated")
    assert diff < TOL
    assert force_diff < 10 * TOL
