"""polebench's exported checkpoints run in onnxruntime as they run in polebench.

`polebench export` writes the ONNX file; onnx's checker validates it (with shape inference);
onnxruntime runs it on 100 000 states; `polebench act` runs the *checkpoint* (polebench's own
forward, not the exported graph) on the same states. Discrete: identical actions, outputs
within TOL; continuous (clipped and tanh-squashed Gaussian heads, trained here for a few
updates): outputs and forces within TOL.
"""

import os

import numpy as np
import onnx

from conftest import FIXTURES, ort_outputs, polebench_act, run_polebench, states

N = 100_000
SEED = 7
TOL = 1e-5


def export(ckpt: str, tmp_path) -> str:
    out = str(tmp_path / (os.path.basename(ckpt).rsplit(".", 1)[0] + ".onnx"))
    done = run_polebench("export", "--ckpt", ckpt, "-o", out)
    assert done.returncode == 0, done.stderr
    model = onnx.load(out)
    onnx.checker.check_model(model, full_check=True)
    return out


def train(tmp_path, *flags: str) -> str:
    out = tmp_path / "run"
    done = run_polebench("train", "--family", "continuous", "--budget", "2048", "--seed", "3",
                         "--out", str(out), "--ignore-load", *flags)
    assert done.returncode == 0, done.stderr
    return str(out / "seed3.safetensors")


def test_exported_discrete_checkpoint_same_actions(tmp_path):
    ckpt = os.path.join(FIXTURES, "robust_run_seed2.safetensors")
    path = export(ckpt, tmp_path)
    meta = {p.key: p.value for p in onnx.load(path).metadata_props}
    assert meta["polebench.output"] == "logits" and meta["polebench.seed"] == "2"
    obs = states(N, SEED)
    ort_out = ort_outputs(path, obs)
    ours = polebench_act(ckpt, obs, tmp_path)
    diff = float(np.max(np.abs(ort_out - ours["outputs"])))
    mismatches = int(np.sum(ort_out.argmax(axis=1) != np.asarray(ours["actions"])))
    print(f"\nexported {ckpt}: {N} states, max |onnxruntime - polebench| = {diff:.3e}, "
          f"{mismatches} action mismatches (tolerance {TOL:g})")
    assert mismatches == 0
    assert diff < TOL


def check_continuous(tmp_path, squash: str, *flags: str):
    ckpt = train(tmp_path, *flags)
    path = export(ckpt, tmp_path)
    meta = {p.key: p.value for p in onnx.load(path).metadata_props}
    assert meta["polebench.action_squash"] == squash
    obs = states(N, SEED)
    ort_out = ort_outputs(path, obs)
    ours = polebench_act(ckpt, obs, tmp_path)
    diff = float(np.max(np.abs(ort_out - ours["outputs"])))
    u = ort_out[:, 0].astype(np.float64)
    force = 10.0 * (np.tanh(u) if squash == "tanh" else np.clip(u, -1.0, 1.0))
    force_diff = float(np.max(np.abs(force - np.asarray(ours["forces"]))))
    print(f"\nexported {squash} Gaussian: {N} states, max |onnxruntime - polebench| = {diff:.3e}, "
          f"max |force difference| = {force_diff:.3e} N (tolerance {TOL:g})")
    assert diff < TOL
    assert force_diff < 10 * TOL


def test_exported_clipped_gaussian(tmp_path):
    check_continuous(tmp_path, "clip")


def test_exported_tanh_gaussian(tmp_path):
    check_continuous(tmp_path, "tanh", "--tanh-squash")
