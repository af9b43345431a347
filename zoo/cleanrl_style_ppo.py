"""A PPO written for this zoo that follows CleanRL's `ppo.py` recipe and defaults.

Not CleanRL's code: the same algorithm and settings, written independently, so the zoo
has a PPO that is not Stable-Baselines3's. What matches CleanRL's defaults for
CartPole-v1: 4 synchronous envs x 128 steps per rollout, 500k steps requested
(976 iterations of 512), Adam lr 2.5e-4 (eps 1e-5) annealed linearly to 0, 4 epochs of
4 minibatches, gamma 0.99, GAE lambda 0.95, advantage normalisation per minibatch,
clip 0.2 on the ratio and on the value, entropy 0.01, value 0.5, grad-norm clip 0.5,
separate 64-64 tanh actor and critic with orthogonal init (gain sqrt 2; actor head
0.01, critic head 1). Like CleanRL, an episode end by truncation is treated as a
terminal (no bootstrap), and an env resets within the same step it ends.
"""

import math
import time

import gymnasium as gym
import numpy as np
import torch
from torch import nn

DEFAULTS = {
    "env_id": "CartPole-v1",
    "total_timesteps": 500_000,
    "learning_rate": 2.5e-4,
    "adam_eps": 1e-5,
    "anneal_lr": True,
    "num_envs": 4,
    "num_steps": 128,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "num_minibatches": 4,
    "update_epochs": 4,
    "norm_adv": True,
    "clip_coef": 0.2,
    "clip_vloss": True,
    "ent_coef": 0.01,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
    "target_kl": None,
    "net_arch": "actor 4-64-64-2 tanh, critic 4-64-64-1 tanh (separate)",
    "init": "orthogonal, gain sqrt(2) hidden, 0.01 actor head, 1.0 critic head, zero bias",
}


def mlp(out_dim: int, head_gain: float, gen: torch.Generator) -> nn.Sequential:
    net = nn.Sequential(
        nn.Linear(4, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(), nn.Linear(64, out_dim)
    )
    linears = [m for m in net if isinstance(m, nn.Linear)]
    for i, layer in enumerate(linears):
        gain = head_gain if i == len(linears) - 1 else math.sqrt(2.0)
        nn.init.orthogonal_(layer.weight, gain=gain, generator=gen)
        nn.init.zeros_(layer.bias)
    return net


class Agent(nn.Module):
    def __init__(self, gen: torch.Generator):
        super().__init__()
        self.actor = mlp(2, 0.01, gen)
        self.critic = mlp(1, 1.0, gen)


def make_envs(cfg: dict) -> gym.vector.SyncVectorEnv:
    envs = gym.vector.SyncVectorEnv(
        [lambda: gym.make(cfg["env_id"]) for _ in range(cfg["num_envs"])],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
    return envs


def collect(agent, envs, obs, done, running, cfg, gen):
    """One rollout of num_steps per env; returns buffers and the state to continue from.

    `running` holds each env's return so far (CartPole pays 1 per step) and is updated.
    """
    t, n = cfg["num_steps"], cfg["num_envs"]
    buf = {k: torch.zeros((t, n)) for k in ("actions", "logprobs", "rewards", "dones", "values")}
    buf["obs"] = torch.zeros((t, n, 4))
    episode_returns = []
    for step in range(t):
        buf["obs"][step], buf["dones"][step] = obs, done
        with torch.no_grad():
            logits = agent.actor(obs)
            probs = torch.softmax(logits, dim=-1)
            action = torch.multinomial(probs, 1, generator=gen).squeeze(1)
            buf["logprobs"][step] = torch.log_softmax(logits, -1).gather(1, action[:, None])[:, 0]
            buf["values"][step] = agent.critic(obs)[:, 0]
        buf["actions"][step] = action.float()
        next_obs, reward, term, trunc, info = envs.step(action.numpy())
        buf["rewards"][step] = torch.as_tensor(reward, dtype=torch.float32)
        obs = torch.as_tensor(next_obs, dtype=torch.float32)
        done = torch.as_tensor(np.logical_or(term, trunc), dtype=torch.float32)
        running += reward
        ended = np.logical_or(term, trunc)
        episode_returns.extend(running[ended].tolist())
        running[ended] = 0.0
    return buf, obs, done, episode_returns


def advantages(agent, buf, obs, done, cfg):
    """GAE(lambda) with the bootstrap cut at every episode end."""
    with torch.no_grad():
        next_value = agent.critic(obs)[:, 0]
    adv = torch.zeros_like(buf["rewards"])
    last = torch.zeros(cfg["num_envs"])
    for step in reversed(range(cfg["num_steps"])):
        if step == cfg["num_steps"] - 1:
            not_done, value_next = 1.0 - done, next_value
        else:
            not_done, value_next = 1.0 - buf["dones"][step + 1], buf["values"][step + 1]
        delta = buf["rewards"][step] + cfg["gamma"] * value_next * not_done - buf["values"][step]
        last = delta + cfg["gamma"] * cfg["gae_lambda"] * not_done * last
        adv[step] = last
    return adv, adv + buf["values"]


def minibatch_loss(agent, mb, cfg):
    logits = agent.actor(mb["obs"])
    logp_all = torch.log_softmax(logits, -1)
    logp = logp_all.gather(1, mb["actions"].long()[:, None])[:, 0]
    entropy = -(logp_all.exp() * logp_all).sum(-1).mean()
    ratio = (logp - mb["logprobs"]).exp()
    adv = mb["adv"]
    if cfg["norm_adv"]:
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    eps = cfg["clip_coef"]
    pg_loss = torch.max(-adv * ratio, -adv * ratio.clamp(1 - eps, 1 + eps)).mean()
    value = agent.critic(mb["obs"])[:, 0]
    if cfg["clip_vloss"]:
        clipped = mb["values"] + (value - mb["values"]).clamp(-eps, eps)
        v_loss = 0.5 * torch.max((value - mb["ret"]) ** 2, (clipped - mb["ret"]) ** 2).mean()
    else:
        v_loss = 0.5 * ((value - mb["ret"]) ** 2).mean()
    return pg_loss - cfg["ent_coef"] * entropy + cfg["vf_coef"] * v_loss


def update(agent, optimizer, buf, adv, ret, cfg, rng):
    flat = {
        "obs": buf["obs"].reshape(-1, 4),
        "actions": buf["actions"].reshape(-1),
        "logprobs": buf["logprobs"].reshape(-1),
        "values": buf["values"].reshape(-1),
        "adv": adv.reshape(-1),
        "ret": ret.reshape(-1),
    }
    batch = cfg["num_envs"] * cfg["num_steps"]
    size = batch // cfg["num_minibatches"]
    for _ in range(cfg["update_epochs"]):
        order = rng.permutation(batch)
        for start in range(0, batch, size):
            idx = torch.as_tensor(order[start : start + size])
            loss = minibatch_loss(agent, {k: v[idx] for k, v in flat.items()}, cfg)
            optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(agent.parameters(), cfg["max_grad_norm"])
            optimizer.step()


def train(seed: int, cfg: dict = DEFAULTS, log=print):
    """Train one agent; returns (agent, steps_trained)."""
    gen = torch.Generator().manual_seed(seed)
    rng = np.random.default_rng(seed)
    agent = Agent(gen)
    optimizer = torch.optim.Adam(agent.parameters(), lr=cfg["learning_rate"], eps=cfg["adam_eps"])
    envs = make_envs(cfg)
    obs = torch.as_tensor(envs.reset(seed=seed)[0], dtype=torch.float32)
    done = torch.zeros(cfg["num_envs"])
    running = np.zeros(cfg["num_envs"])
    batch = cfg["num_envs"] * cfg["num_steps"]
    iterations = cfg["total_timesteps"] // batch
    recent, started = [], time.time()
    for it in range(iterations):
        if cfg["anneal_lr"]:
            optimizer.param_groups[0]["lr"] = (1.0 - it / iterations) * cfg["learning_rate"]
        buf, obs, done, finished = collect(agent, envs, obs, done, running, cfg, gen)
        recent = (recent + finished)[-20:]
        adv, ret = advantages(agent, buf, obs, done, cfg)
        update(agent, optimizer, buf, adv, ret, cfg, rng)
        if (it + 1) % 100 == 0 and recent:
            log(f"  iter {it + 1}/{iterations} steps {(it + 1) * batch} "
                f"mean return(last 20) {np.mean(recent):.1f} ({time.time() - started:.0f}s)")
    envs.close()
    return agent, iterations * batch
