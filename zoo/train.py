"""Train the polebench zoo: CartPole-v1 policies from Stable-Baselines3 and a CleanRL-style PPO.

    python zoo/train.py train sb3_ppo 0 1 2 3 4     # train, export, evaluate; one record each
    python zoo/train.py manifest                    # gather the records into zoo/manifest.json
    python zoo/train.py table                       # the README's table, from the manifest

Each run writes zoo/policies/NAME.onnx and zoo/.work/records/NAME.json (the SB3 .zip goes to
zoo/.work/models/). Training uses one torch thread and should be started under `nice -n 19`.
See zoo/README.md for the protocol and the figures.
"""

import argparse
import json
import os
import platform
import sys
import time

import gymnasium as gym
import numpy as np
import onnx
import onnxruntime
import stable_baselines3
import torch
from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.torch_layers import FlattenExtractor
from torch import nn

import cleanrl_style_ppo
import evaluate
import onnx_io

ZOO_DIR = os.path.dirname(os.path.abspath(__file__))
CHECK_STATES = 10_000
CHECK_STATES_SEED = 7

# Transcribed from the RL Baselines3 Zoo's tuned CartPole-v1 entries. None of them sets
# `normalize`, so no policy here sits behind VecNormalize.
RL_ZOO = {
    "repository": "DLR-RM/rl-baselines3-zoo",
    "commit": "22e3ff2450fd92033f7f032915e1f64894a09584",
    "describe": "v2.8.0-1-g22e3ff2 (2026-04-23)",
}
SB3_RUNS = {
    "sb3_ppo": {
        "cls": PPO,
        "algorithm": "ppo",
        "output": "logits",
        "source_file": "hyperparams/ppo.yml",
        "zoo": {
            "n_envs": 8, "n_timesteps": 1e5, "policy": "MlpPolicy", "n_steps": 32,
            "batch_size": 256, "gae_lambda": 0.8, "gamma": 0.98, "n_epochs": 20,
            "ent_coef": 0.0, "learning_rate": "lin_0.001", "clip_range": "lin_0.2",
        },
    },
    "sb3_a2c": {
        "cls": A2C,
        "algorithm": "a2c",
        "output": "logits",
        "source_file": "hyperparams/a2c.yml",
        "zoo": {"n_envs": 8, "n_timesteps": 5e5, "policy": "MlpPolicy", "ent_coef": 0.0},
    },
    "sb3_dqn": {
        "cls": DQN,
        "algorithm": "dqn",
        "output": "q_values",
        "source_file": "hyperparams/dqn.yml",
        "zoo": {
            "n_timesteps": 5e4, "policy": "MlpPolicy", "learning_rate": 2.3e-3,
            "batch_size": 64, "buffer_size": 100000, "learning_starts": 1000, "gamma": 0.99,
            "target_update_interval": 10, "train_freq": 256, "gradient_steps": 128,
            "exploration_fraction": 0.16, "exploration_final_eps": 0.04,
            "policy_kwargs": "dict(net_arch=[256, 256])",
        },
    },
}
# Attributes read back from the trained SB3 model, so SB3's own defaults are on record too.
SB3_EFFECTIVE = [
    "n_envs", "learning_rate", "clip_range", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef",
    "vf_coef", "max_grad_norm", "normalize_advantage", "use_rms_prop", "rms_prop_eps",
    "buffer_size", "learning_starts", "tau", "train_freq", "gradient_steps",
    "target_update_interval", "exploration_fraction", "exploration_initial_eps",
    "exploration_final_eps",
]


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def linear(initial: float):
    """The RL Zoo's `lin_X`: X times the fraction of training remaining."""
    return lambda progress_remaining: progress_remaining * initial


def sb3_kwargs(zoo: dict) -> dict:
    kwargs = {}
    for key, value in zoo.items():
        if key in ("n_envs", "n_timesteps", "policy"):
            continue
        if isinstance(value, str) and value.startswith("lin_"):
            value = linear(float(value[4:]))
        elif key == "policy_kwargs":
            value = {"net_arch": [256, 256]}  # the one policy_kwargs string above
        kwargs[key] = value
    return kwargs


class Greedy(nn.Module):
    """obs -> logits or Q-values: the part of a trained network that picks the greedy action."""

    def __init__(self, *parts: nn.Module):
        super().__init__()
        self.parts = nn.Sequential(*parts)

    def forward(self, obs):
        return self.parts(obs)


def sb3_greedy_net(model) -> nn.Module:
    """The trained SB3 policy's greedy head, without the (identity) flatten extractor."""
    policy = model.policy
    if isinstance(model, DQN):
        assert isinstance(policy.q_net.features_extractor, FlattenExtractor)
        return Greedy(policy.q_net.q_net)
    assert isinstance(policy.pi_features_extractor, FlattenExtractor)
    return Greedy(policy.mlp_extractor.policy_net, policy.action_net)


def effective(model) -> dict:
    out = {}
    for name in SB3_EFFECTIVE:
        if hasattr(model, name):
            value = getattr(model, name)
            if callable(value):
                value = "schedule (see rl_zoo)"
            out[name] = value if isinstance(value, (int, float, bool)) else str(value)
    out["optimizer"] = type(model.policy.optimizer).__name__
    out["net"] = str(sb3_greedy_net(model).parts)
    return out


def train_sb3(run: str, seed: int) -> tuple:
    spec = SB3_RUNS[run]
    zoo = spec["zoo"]
    env = make_vec_env("CartPole-v1", n_envs=zoo.get("n_envs", 1), seed=seed)
    model = spec["cls"](zoo["policy"], env, seed=seed, device="cpu", **sb3_kwargs(zoo))
    model.learn(total_timesteps=int(zoo["n_timesteps"]))
    os.makedirs(os.path.join(ZOO_DIR, ".work", "models"), exist_ok=True)
    model.save(os.path.join(ZOO_DIR, ".work", "models", f"{run}_seed{seed}.zip"))
    hyper = {"rl_zoo": zoo, "effective": effective(model)}
    source = dict(RL_ZOO, file=spec["source_file"], entry="CartPole-v1")

    def greedy_actions(states):
        return model.predict(states, deterministic=True)[0]

    hyper["steps_requested"] = int(zoo["n_timesteps"])
    return sb3_greedy_net(model), greedy_actions, int(model.num_timesteps), hyper, source


def train_cleanrl(seed: int) -> tuple:
    agent, steps = cleanrl_style_ppo.train(seed, log=log)
    source = {
        "repository": "vwxyzjn/cleanrl",
        "commit": "fe8d8a03c41a7ef5b523e2e354bd01c363e786bb",
        "file": "cleanrl/ppo.py",
        "note": "defaults of ppo.py (file last changed in e421c2e, 2023-11-27); own implementation",
    }

    def greedy_actions(states):
        with torch.no_grad():
            return agent.actor(torch.as_tensor(states)).argmax(-1).numpy()

    return Greedy(agent.actor), greedy_actions, steps, dict(cleanrl_style_ppo.DEFAULTS), source


def versions() -> dict:
    return {
        "python": platform.python_version(),
        "torch": torch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gym.__version__,
        "onnx": onnx.__version__,
        "onnxruntime": onnxruntime.__version__,
        "numpy": np.__version__,
    }


def cross_check(net: nn.Module, greedy_actions, path: str) -> dict:
    """onnxruntime on the written file against the torch policy on 10 000 random states."""
    states = onnx_io.random_states(CHECK_STATES, CHECK_STATES_SEED)
    ort_out = onnx_io.run(onnx_io.session(path), states)
    with torch.no_grad():
        torch_out = net(torch.as_tensor(states)).numpy()
    torch_actions = np.asarray(greedy_actions(states))
    return {
        "states": CHECK_STATES,
        "states_rng": f"numpy default_rng({CHECK_STATES_SEED}).uniform(-h, h), "
                      "h = [2.4, 3.0, 0.21, 3.5], float32",
        "torch_greedy": "library's own greedy action (SB3 predict(deterministic=True); "
                        "argmax of the actor for cleanrl-style)",
        "action_mismatches": int(np.sum(ort_out.argmax(-1) != torch_actions)),
        "max_abs_output_diff": float(np.max(np.abs(ort_out - torch_out))),
    }


def train_one(run: str, seed: int) -> None:
    name = f"{run}_seed{seed}"
    log(f"{name}: training (load average {os.getloadavg()[0]:.2f})")
    load_start, wall, cpu = os.getloadavg(), time.time(), time.process_time()
    if run == "cleanrl_ppo":
        net, greedy_actions, steps, hyper, source = train_cleanrl(seed)
        algorithm, library, output = "ppo", "cleanrl-style", "logits"
    else:
        net, greedy_actions, steps, hyper, source = train_sb3(run, seed)
        spec = SB3_RUNS[run]
        algorithm, library, output = spec["algorithm"], "sb3", spec["output"]
    wall, cpu = time.time() - wall, time.process_time() - cpu
    rel = os.path.join("policies", f"{name}.onnx")
    path = os.path.join(ZOO_DIR, rel)
    meta = {"polebench.output": output, "algorithm": algorithm, "library": library,
            "seed": str(seed)}
    onnx_io.export(net, path, output, meta)
    sess = onnx_io.session(path)
    returns = evaluate.seeded_returns(sess)
    fixed = evaluate.fixed_start_returns(sess, evaluate.fixed_start_states())
    record = {
        "name": name, "file": rel, "sha256": onnx_io.sha256(path),
        "bytes": os.path.getsize(path), "algorithm": algorithm, "library": library,
        "output": output, "vecnormalize": None, "seed": seed, "steps_trained": steps,
        "hyperparameters": hyper, "hyperparameter_source": source, "versions": versions(),
        "training": {"wall_seconds": round(wall, 1), "cpu_seconds": round(cpu, 1),
                     "torch_threads": torch.get_num_threads(),
                     "load_average_start": list(load_start),
                     "load_average_end": list(os.getloadavg())},
        "greedy_mean_return": float(np.mean(returns)),
        "greedy_min_return": float(np.min(returns)),
        "greedy_returns": returns,
        "fixed_start_returns": fixed,
        "onnxruntime_check": cross_check(net, greedy_actions, path),
    }
    records = os.path.join(ZOO_DIR, ".work", "records")
    os.makedirs(records, exist_ok=True)
    with open(os.path.join(records, f"{name}.json"), "w") as f:
        json.dump(record, f, indent=1)
    log(f"{name}: {steps} steps in {wall:.0f}s wall / {cpu:.0f}s cpu; mean return "
        f"{record['greedy_mean_return']:.1f}, fixed-start min {min(fixed):.0f}, "
        f"ort mismatches {record['onnxruntime_check']['action_mismatches']}")


def write_manifest() -> None:
    records_dir = os.path.join(ZOO_DIR, ".work", "records")
    order = ["sb3_ppo", "sb3_a2c", "sb3_dqn", "cleanrl_ppo"]
    records = []
    for fname in os.listdir(records_dir):
        with open(os.path.join(records_dir, fname)) as f:
            records.append(json.load(f))
    records.sort(key=lambda r: (order.index(r["name"].rsplit("_seed", 1)[0]), r["seed"]))
    for r in records:  # the record must still describe the committed file
        if onnx_io.sha256(os.path.join(ZOO_DIR, r["file"])) != r["sha256"]:
            sys.exit(f"{r['file']}: sha256 differs from its training record")
    manifest = {
        "format": "polebench-zoo/1",
        "env": "CartPole-v1 (gymnasium)",
        "onnx_convention": {
            "input": "obs float32 [batch, 4]",
            "output": "logits [batch, 2] (ppo, a2c) or q_values [batch, 2] (dqn); "
                      "greedy action = argmax",
            "metadata": "polebench.output = logits | q_values; algorithm; library; seed; "
                        "obs_mean, obs_var, clip_obs, epsilon only behind VecNormalize",
        },
        "greedy_eval": {
            "episodes": evaluate.EVAL_EPISODES,
            "reset": f"episode i: env.reset(seed={evaluate.EVAL_SEED_BASE} + i), i = 0..99",
            "policy": "argmax of the .onnx output, run by onnxruntime",
        },
        "fixed_starts": {
            "protocol": f"env.reset(seed={evaluate.FIXED_STARTS_RESET_SEED}); "
                        "env.unwrapped.state = state (float64); first obs = state as float32",
            "rng": f"numpy default_rng({evaluate.FIXED_STARTS_SEED}).uniform(-0.05, 0.05, "
                   f"size=({evaluate.FIXED_STARTS}, 4))",
            "states": evaluate.fixed_start_states().tolist(),
        },
        "policies": records,
    }
    with open(os.path.join(ZOO_DIR, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    log(f"manifest.json: {len(records)} policies")


def print_table() -> None:
    """The README's table of returns, from manifest.json."""
    with open(os.path.join(ZOO_DIR, "manifest.json")) as f:
        manifest = json.load(f)
    print("| policy | algorithm | library | seed | steps | mean return (100 ep.) | min (100 ep.) "
          "| min of 20 fixed starts | train CPU s | train wall s | bytes | ort mismatches "
          "| max abs output diff |")
    print("|" + "---|" * 13)
    for r in manifest["policies"]:
        t, c = r["training"], r["onnxruntime_check"]
        print(f"| {r['name']} | {r['algorithm']} | {r['library']} | {r['seed']} "
              f"| {r['steps_trained']} | {r['greedy_mean_return']:.2f} "
              f"| {r['greedy_min_return']:.0f} | {min(r['fixed_start_returns']):.0f} "
              f"| {t['cpu_seconds']:.0f} | {t['wall_seconds']:.0f} | {r['bytes']} "
              f"| {c['action_mismatches']} | {c['max_abs_output_diff']:.1e} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    tr = sub.add_parser("train", help="train, export and evaluate policies")
    tr.add_argument("run", choices=[*SB3_RUNS, "cleanrl_ppo"])
    tr.add_argument("seeds", type=int, nargs="+")
    sub.add_parser("manifest", help="gather training records into manifest.json")
    sub.add_parser("table", help="print the README's returns table from manifest.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.cmd == "train":
        for seed in args.seeds:
            train_one(args.run, seed)
    elif args.cmd == "manifest":
        write_manifest()
    else:
        print_table()


if __name__ == "__main__":
    main()
