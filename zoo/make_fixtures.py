"""Regenerate the PyTorch-exported ONNX fixtures in tests/fixtures/ (issue 13, item 3).

    python zoo/make_fixtures.py [--out tests/fixtures]

Three small networks with seeded random weights, exported by torch.onnx and run by
onnxruntime; each .onnx file gets an _expected.json with 1 000 fixed random states and
onnxruntime's outputs for them:
  onnx_torch_policy        4-64-64-2 tanh, output `logits`; expected logits and argmax actions
  onnx_torch_continuous    4-64-64-1 tanh, output `action` (raw, outside [-1, 1] on many
                           states); expected raw action and force = 10 * clip(a, -1, 1)
  onnx_torch_vecnormalize  4-16-2 tanh behind SB3 VecNormalize statistics stored as metadata;
                           expected normalised observations (from SB3's own VecNormalize),
                           logits and actions
Numbers are float32 values written as the shortest float64 decimal of the exact float32
value, so parsing as f64 and casting to f32 gives the same bits.
"""

import argparse
import json
import os

import numpy as np
import torch
from torch import nn

import onnx_io

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STATES = 1000
STATES_SEED = 2024
VECNORM_CLIP_OBS = 10.0  # SB3 default; the fixture states still reach it
VECNORM_EPSILON = 1e-8


def mlp(sizes, head_std: float, seed: int) -> nn.Sequential:
    """tanh MLP with weights N(0, 1/fan_in) (head: N(0, head_std^2/fan_in)), seeded."""
    gen = torch.Generator().manual_seed(seed)
    layers = []
    for i, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        layer = nn.Linear(fan_in, fan_out)
        std = (head_std if i == len(sizes) - 2 else 1.0) / np.sqrt(fan_in)
        with torch.no_grad():
            layer.weight.normal_(0.0, std, generator=gen)
            layer.bias.normal_(0.0, 0.1, generator=gen)
        layers += [layer, nn.Tanh()]
    return nn.Sequential(*layers[:-1])


def f32_list(a: np.ndarray) -> list:
    return np.asarray(a, dtype=np.float32).astype(np.float64).tolist()


def max_diff(path: str, obs: np.ndarray, ort_out: np.ndarray) -> float:
    """Largest |onnxruntime - numpy| output difference; refuses anything above 1e-5."""
    diff = float(np.max(np.abs(onnx_io.numpy_forward(path, obs) - ort_out)))
    if not diff < 1e-5:
        raise RuntimeError(f"{path}: onnxruntime and numpy differ by {diff}")
    return diff


def states() -> np.ndarray:
    return onnx_io.random_states(STATES, STATES_SEED)


def write_json(path: str, doc: dict) -> None:
    with open(path, "w") as f:
        json.dump(doc, f)
        f.write("\n")


def common(name: str, obs: np.ndarray, output: str, meta: dict) -> dict:
    return {
        "file": f"{name}.onnx",
        "made_by": "zoo/make_fixtures.py (torch.onnx legacy exporter, opset 17; onnxruntime)",
        "states_rng": f"numpy default_rng({STATES_SEED}).uniform(-h, h), "
                      "h = [2.4, 3.0, 0.21, 3.5], float32",
        "output_name": output,
        "check": "onnxruntime against a float64 numpy evaluation of the same graph",
        "metadata": meta,
        "states": f32_list(obs),
    }


def discrete(out: str) -> None:
    name = "onnx_torch_policy"
    path = os.path.join(out, f"{name}.onnx")
    meta = {"polebench.output": "logits", "algorithm": "random-mlp"}
    onnx_io.export(mlp([4, 64, 64, 2], 3.0, seed=1), path, "logits", meta)
    obs = states()
    logits = onnx_io.run(onnx_io.session(path), obs)
    doc = common(name, obs, "logits", meta)
    doc["numpy_max_abs_diff"] = max_diff(path, obs, logits)
    doc["logits"] = f32_list(logits)
    doc["actions"] = logits.argmax(-1).tolist()
    doc["min_logit_margin"] = float(np.min(np.abs(logits[:, 0] - logits[:, 1])))
    write_json(os.path.join(out, f"{name}_expected.json"), doc)


def continuous(out: str) -> None:
    name = "onnx_torch_continuous"
    path = os.path.join(out, f"{name}.onnx")
    meta = {"polebench.output": "action", "polebench.action_squash": "clip",
            "algorithm": "random-mlp"}
    onnx_io.export(mlp([4, 64, 64, 1], 2.0, seed=2), path, "action", meta)
    obs = states()
    action = onnx_io.run(onnx_io.session(path), obs)
    doc = common(name, obs, "action", meta)
    doc["numpy_max_abs_diff"] = max_diff(path, obs, action)
    doc["action"] = f32_list(action)
    doc["force"] = f32_list(10.0 * np.clip(action, -1.0, 1.0))
    doc["outside_unit_interval"] = int(np.sum(np.abs(action) > 1.0))
    write_json(os.path.join(out, f"{name}_expected.json"), doc)


def vecnormalize_stats():
    """Real VecNormalize statistics: SB3's running mean/var over random-action CartPole steps."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    env = VecNormalize(make_vec_env("CartPole-v1", n_envs=4, seed=3), norm_obs=True,
                       norm_reward=False, clip_obs=VECNORM_CLIP_OBS, epsilon=VECNORM_EPSILON)
    env.reset()
    rng = np.random.default_rng(3)
    for _ in range(500):
        env.step(rng.integers(0, 2, size=4))
    return env


def vecnormalize(out: str) -> None:
    name = "onnx_torch_vecnormalize"
    path = os.path.join(out, f"{name}.onnx")
    env = vecnormalize_stats()
    rms = env.obs_rms
    meta = {"polebench.output": "logits", "algorithm": "random-mlp"}
    meta.update(onnx_io.vecnormalize_metadata(rms.mean, rms.var, env.clip_obs, env.epsilon))
    onnx_io.export(mlp([4, 16, 2], 3.0, seed=4), path, "logits", meta)
    obs = states()
    normalised = env.normalize_obs(obs.astype(np.float64)).astype(np.float32)  # SB3's own code
    ours = np.clip((obs - rms.mean) / np.sqrt(rms.var + env.epsilon), -env.clip_obs,
                   env.clip_obs).astype(np.float32)
    assert np.array_equal(normalised, ours), "VecNormalize formula in the README is wrong"
    logits = onnx_io.run(onnx_io.session(path), normalised)
    doc = common(name, obs, "logits", meta)
    doc["numpy_max_abs_diff"] = max_diff(path, normalised, logits)
    doc["normalisation"] = "obs' = clip((obs - obs_mean) / sqrt(obs_var + epsilon), " \
                           "-clip_obs, clip_obs), in float64, then float32"
    doc["normalised_states"] = f32_list(normalised)
    doc["clipped_components"] = int(np.sum(np.abs(normalised) >= env.clip_obs))
    doc["logits"] = f32_list(logits)
    doc["actions"] = logits.argmax(-1).tolist()
    write_json(os.path.join(out, f"{name}_expected.json"), doc)
    env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "tests", "fixtures"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    discrete(args.out)
    continuous(args.out)
    vecnormalize(args.out)


if __name__ == "__main__":
    main()
