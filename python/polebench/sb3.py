"""``VectorCartPole`` behind Stable-Baselines3's ``VecEnv`` interface.

SB3 does not take a ``gymnasium.vector.VectorEnv``: its vector environments reset an ended
episode within the same step and put the last observation in ``infos[i]["terminal_observation"]``.
``SB3VecEnv`` runs the Rust batch in gymnasium's ``SAME_STEP`` mode, which is exactly that, and
builds SB3's per-environment info dicts (as ``DummyVecEnv`` does, with ``"TimeLimit.truncated"``).
Wrap it in ``VecMonitor`` for episode statistics::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from polebench.sb3 import SB3VecEnv
    model = PPO("MlpPolicy", VecMonitor(SB3VecEnv(8, seed=0)), seed=0).learn(10_000)

Importing this module needs stable-baselines3; the rest of polebench does not.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .vector import VectorCartPole


class SB3VecEnv(VecEnv):
    """``num_envs`` CartPole-v1 environments stepped in Rust, as an SB3 ``VecEnv``."""

    def __init__(self, num_envs: int, seed: Optional[int] = None, max_episode_steps: int = 500):
        self.venv = VectorCartPole(
            num_envs, autoreset_mode=AutoresetMode.SAME_STEP, max_episode_steps=max_episode_steps
        )
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._next_seed = seed
        self._actions: Optional[np.ndarray] = None

    def seed(self, seed: Optional[int] = None) -> Sequence[Optional[int]]:
        self._next_seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        obs, _ = self.venv.reset(seed=self._next_seed)
        self._next_seed = None
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminations, truncations, final = self.venv._core.step(self._actions)
        dones = terminations | truncations
        infos: List[dict] = [{"TimeLimit.truncated": t} for t in (truncations & ~terminations).tolist()]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = final[i]
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> List[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        raise AttributeError(f"SB3VecEnv's environments share one Rust batch; cannot set {attr_name!r} per environment")

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> List[Any]:
        raise AttributeError(f"SB3VecEnv has no per-environment method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> List[bool]:
        return [False for _ in self._get_indices(indices)]
