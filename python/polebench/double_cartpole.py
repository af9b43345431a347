"""``DoubleCartPoleEnv`` and ``VectorDoubleCartPole``: polebench's double inverted pendulum on a
cart (``plants::double_cartpole``; CartPole-v1's cart with two of its poles stacked, derived in
``docs/plants/double_cartpole.md``), registered as ``polebench/DoubleCartPole-v0``.

The state and observation are ``[x, ẋ, θ₁, θ̇₁, θ₂, θ̇₂]`` (absolute angles from the upright);
the episode ends when ``|x| > 2.4`` or either ``|θᵢ| > 12°`` and is truncated at 500 steps;
every step earns 1. Actions are CartPole-v1's two pushes of ±10 N by default, or with
``continuous=True`` a force in ``[−10, 10]`` N (clipped there). Resets draw
``uniform(-0.05, 0.05, size=(6,))`` from ``self.np_random``, CartPole-v1's bounds.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import logger, spaces
from gymnasium.envs.classic_control import utils

from .plant_env import PlantEnv, check_render_mode
from .plant_vector import PlantVectorEnv

MAX_EPISODE_STEPS = 500
FORCE_MAG = 10.0
X_THRESHOLD = 2.4
# Written as CartPole-v1 writes it, as the Rust plant's Params do.
THETA_THRESHOLD_RADIANS = 12 * 2 * math.pi / 360
RESET_LOW, RESET_HIGH = -0.05, 0.05


def observation_space() -> spaces.Box:
    """Bounds at twice the termination limits, as CartPole-v1's; the speeds unbounded."""
    t = THETA_THRESHOLD_RADIANS * 2
    high = np.array([X_THRESHOLD * 2, np.inf, t, np.inf, t, np.inf], dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32)


def action_space(continuous: bool) -> spaces.Space:
    if continuous:
        return spaces.Box(low=-FORCE_MAG, high=FORCE_MAG, shape=(1,), dtype=np.float32)
    return spaces.Discrete(2)


def reset_bounds(options: Optional[Dict[str, Any]]) -> Tuple[float, float]:
    try:
        return utils.maybe_parse_reset_bounds(options, RESET_LOW, RESET_HIGH)
    except ValueError as e:
        raise ValueError(f"invalid options['low'] / options['high']: {e}") from e


class DoubleCartPoleEnv(PlantEnv):
    """The double cart-pole as a ``gymnasium.Env``. A step after termination earns 0 (with
    gymnasium's warning), as CartPole-v1's does."""

    metadata = {"render_modes": [], "render_fps": 50}
    plant = "double-cartpole"
    gym_name = "DoubleCartPole-v0"

    def __init__(
        self,
        max_episode_steps: Optional[int] = MAX_EPISODE_STEPS,
        render_mode: Optional[str] = None,
        continuous: bool = False,
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        if not isinstance(continuous, bool):
            raise TypeError(f"invalid continuous: {continuous!r} (expected True or False)")
        super().__init__(max_episode_steps, continuous)
        self.render_mode = render_mode
        self.continuous = continuous
        self.action_space = action_space(continuous)
        self.observation_space = observation_space()
        self.steps_beyond_terminated: Optional[int] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        low, high = reset_bounds(options)
        self._started(self.np_random.uniform(low=low, high=high, size=(6,)))
        self.steps_beyond_terminated = None
        return self._model.observe(self.state), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated = self._step(action)
        if terminated:
            if self.steps_beyond_terminated is None:
                self.steps_beyond_terminated = 0
            else:
                if self.steps_beyond_terminated == 0:
                    logger.warn(
                        "step() called after the episode terminated: call reset() first; the steps taken "
                        "after termination earn 0 reward, as in CartPole-v1"
                    )
                self.steps_beyond_terminated += 1
                reward = 0.0
        return obs, reward, terminated, truncated, {}


def registered_env(**kwargs: Any) -> DoubleCartPoleEnv:
    """What ``gym.make("polebench/DoubleCartPole-v0")`` builds: no clock of its own
    (``TimeLimit``'s); ``continuous=True`` passes through ``make``'s keyword arguments."""
    return DoubleCartPoleEnv(max_episode_steps=None, **kwargs)


class VectorDoubleCartPole(PlantVectorEnv):
    """``num_envs`` double cart-poles stepped as one batch in Rust; actions ``(num_envs,)`` ints
    0/1, or ``(num_envs, 1)`` forces with ``continuous=True``; observations ``(num_envs, 6)``.
    ``reset`` takes gymnasium's ``seed`` and the options ``reset_mask``, ``low`` and ``high``."""

    plant = "double-cartpole"

    def __init__(
        self, num_envs: int, *, max_episode_steps: int = MAX_EPISODE_STEPS, continuous: bool = False, **kwargs: Any
    ):
        if not isinstance(continuous, bool):
            raise TypeError(f"invalid continuous: {continuous!r} (expected True or False)")
        super().__init__(
            num_envs, observation_space(), action_space(continuous), max_episode_steps, continuous=continuous, **kwargs
        )

    def _bounds(self, options: Dict[str, Any]) -> Tuple[Optional[list], Optional[list]]:
        low, high = reset_bounds(options)
        return [float(low)] * 6, [float(high)] * 6
