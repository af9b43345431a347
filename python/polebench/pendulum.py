"""``PendulumEnv`` and ``VectorPendulum``: gymnasium's Pendulum-v1 stepped by polebench's Rust
plant (``plants::pendulum``, bit for bit with gymnasium 1.4.0's step, observation and reward).

Resets draw ``uniform(low=-high, high=high)`` with ``high = [x_init, y_init]`` (default
``[π, 1]``) from numpy's generator, as gymnasium's do, so the same seed gives the same episodes
as ``gym.make("Pendulum-v1")``. The torque is read as the float32 the action space holds (a
float64 action is rounded to float32 first, where gymnasium's own step would keep float64).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control import utils

from .plant_env import PlantEnv, check_render_mode
from .plant_vector import PlantVectorEnv

MAX_EPISODE_STEPS = 200
MAX_SPEED = 8.0
MAX_TORQUE = 2.0
# gymnasium's default for PendulumEnv's `g` argument.
DEFAULT_G = 10.0
# Pendulum-v1's reset bounds, gymnasium's DEFAULT_X and DEFAULT_Y.
DEFAULT_X, DEFAULT_Y = np.pi, 1.0


def observation_space() -> spaces.Box:
    high = np.array([1.0, 1.0, MAX_SPEED], dtype=np.float32)
    return spaces.Box(low=-high, high=high, dtype=np.float32)


def action_space() -> spaces.Box:
    return spaces.Box(low=-MAX_TORQUE, high=MAX_TORQUE, shape=(1,), dtype=np.float32)


def reset_high(options: Optional[Dict[str, Any]]) -> np.ndarray:
    """``[x_init, y_init]`` read as Pendulum-v1 reads them (gymnasium's ``verify_number_and_cast``)."""
    if options is None:
        return np.array([DEFAULT_X, DEFAULT_Y])
    x = options.get("x_init") if "x_init" in options else DEFAULT_X
    y = options.get("y_init") if "y_init" in options else DEFAULT_Y
    try:
        return np.array([utils.verify_number_and_cast(x), utils.verify_number_and_cast(y)])
    except ValueError as e:
        raise ValueError(f"invalid options['x_init'] / options['y_init']: {e}") from e


class PendulumEnv(PlantEnv):
    """Pendulum-v1 with polebench's Rust plant: spaces, reset, step, reward (minus the cost of
    the state a step starts from) and observation ``[cos θ, sin θ, θ̇]`` are gymnasium's.
    ``env.state`` is the float64 ``[θ, θ̇]``; ``g`` is gymnasium's gravity argument (10 m/s²)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    plant = "pendulum"
    gym_name = "Pendulum-v1"

    def __init__(
        self,
        max_episode_steps: Optional[int] = MAX_EPISODE_STEPS,
        render_mode: Optional[str] = None,
        g: float = DEFAULT_G,
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        super().__init__(max_episode_steps, g=g)
        self.render_mode = render_mode
        self.g = g
        self.max_speed = MAX_SPEED
        self.max_torque = MAX_TORQUE
        self.action_space = action_space()
        self.observation_space = observation_space()
        self.last_u: Optional[float] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        high = reset_high(options)
        self._started(self.np_random.uniform(low=-high, high=high))
        self.last_u = None
        return self._model.observe(self.state), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated = self._step(action)
        self.last_u = float(np.clip(np.float32(np.asarray(action).reshape(-1)[0]), -MAX_TORQUE, MAX_TORQUE))
        return obs, reward, terminated, truncated, {}

    def _gym_env(self) -> Any:
        from gymnasium.envs.classic_control.pendulum import PendulumEnv as GymPendulum

        return GymPendulum(render_mode=self.render_mode)

    def _paint(self, painter: Any) -> None:
        super()._paint(painter)
        painter.last_u = self.last_u


def registered_env(**kwargs: Any) -> PendulumEnv:
    """What ``gym.make("polebench/Pendulum-v1")`` builds: no clock of its own (``TimeLimit``'s)."""
    return PendulumEnv(max_episode_steps=None, **kwargs)


class VectorPendulum(PlantVectorEnv):
    """``num_envs`` Pendulum-v1 environments stepped as one batch in Rust; actions ``(num_envs,
    1)`` torques, observations ``(num_envs, 3)``. ``reset`` takes gymnasium's ``seed`` and the
    options ``reset_mask``, ``x_init`` and ``y_init``; ``g`` is PendulumEnv's."""

    plant = "pendulum"

    def __init__(
        self, num_envs: int, *, max_episode_steps: int = MAX_EPISODE_STEPS, g: float = DEFAULT_G, **kwargs: Any
    ):
        super().__init__(num_envs, observation_space(), action_space(), max_episode_steps, g=g, **kwargs)

    def _bounds(self, options: Dict[str, Any]) -> Tuple[Optional[list], Optional[list]]:
        high = reset_high(options)
        return list(-high), list(high)
