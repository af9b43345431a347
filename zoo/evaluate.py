"""Greedy evaluation of an exported policy in gymnasium's own CartPole-v1.

Everything here runs the committed .onnx file through onnxruntime, so the figures in the
manifest belong to exactly the bytes polebench later imports.
"""

import gymnasium as gym
import numpy as np

from onnx_io import run

EVAL_EPISODES = 100
EVAL_SEED_BASE = 1000  # episode i starts from env.reset(seed=1000 + i)
FIXED_STARTS = 20
FIXED_STARTS_SEED = 13  # numpy default_rng seed of the 20 fixed start states
FIXED_STARTS_RESET_SEED = 0  # env.reset(seed=0) before each state is written


def greedy_action(sess, obs: np.ndarray) -> int:
    return int(np.argmax(run(sess, obs[None, :])[0]))


def episode_return(sess, env, obs: np.ndarray) -> float:
    total = 0.0
    while True:
        obs, reward, terminated, truncated, _ = env.step(greedy_action(sess, obs))
        total += float(reward)
        if terminated or truncated:
            return total


def seeded_returns(sess) -> list:
    """Returns of EVAL_EPISODES episodes, episode i reset with seed EVAL_SEED_BASE + i."""
    env = gym.make("CartPole-v1")
    out = []
    for i in range(EVAL_EPISODES):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + i)
        out.append(episode_return(sess, env, obs))
    env.close()
    return out


def fixed_start_states() -> np.ndarray:
    """The 20 start states, float64, drawn U(-0.05, 0.05)^4 like CartPole-v1's own reset."""
    rng = np.random.default_rng(FIXED_STARTS_SEED)
    return rng.uniform(-0.05, 0.05, size=(FIXED_STARTS, 4))


def fixed_start_returns(sess, states: np.ndarray) -> list:
    """Returns from states written into env.unwrapped.state after a reset.

    The observation the policy first sees is the state cast to float32, exactly what
    CartPole-v1 itself returns from that state.
    """
    env = gym.make("CartPole-v1")
    out = []
    for state in states:
        env.reset(seed=FIXED_STARTS_RESET_SEED)
        env.unwrapped.state = np.array(state, dtype=np.float64)
        out.append(episode_return(sess, env, np.array(state, dtype=np.float32)))
    env.close()
    return out
