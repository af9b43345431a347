"""``CartPoleEnv``: gymnasium's CartPole-v1, stepped by polebench's Rust plant.

The dynamics are polebench's ``explicit_euler``, which reproduces gymnasium's ``CartPoleEnv.step``
bit for bit (same constants, same operation order, libm ``sin``/``cos``, no fused multiply-add).
Resets draw from ``self.np_random`` exactly as gymnasium's do, so the same seed gives the same
episodes as ``gym.make("CartPole-v1")``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import logger, spaces
from gymnasium.envs.classic_control import utils

from . import _core
from .plant_env import GymDrawn

MAX_EPISODE_STEPS = 500
X_THRESHOLD = 2.4
# Written as CartPole-v1 writes it (math.radians(12) differs by one ulp).
THETA_THRESHOLD_RADIANS = 12 * 2 * math.pi / 360
# CartPole-v1's uniform reset bounds.
RESET_LOW, RESET_HIGH = -0.05, 0.05


def observation_space() -> spaces.Box:
    """CartPole-v1's observation space (bounds at twice the termination limits)."""
    high = np.array([X_THRESHOLD * 2, np.inf, THETA_THRESHOLD_RADIANS * 2, np.inf], dtype=np.float32)
    return spaces.Box(-high, high, dtype=np.float32)


def exact_state(value: Any, what: str = "options['state']") -> np.ndarray:
    """``value`` as a float64 ``[x, x_dot, theta, theta_dot]`` within ±``STATE_BOUND`` (the CLI's
    bound on every given state, declared once in Rust), or a ``ValueError``."""
    expected = (
        f"invalid {what}: {value!r} (expected 4 finite floats x, x_dot, theta, theta_dot, "
        f"each within ±{_core.STATE_BOUND:g})"
    )
    try:
        s = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(expected) from e
    if s.shape != (4,) or not np.all(np.abs(s) <= _core.STATE_BOUND):
        raise ValueError(expected)
    return s


def reset_bounds(options: Optional[Dict[str, Any]]) -> Tuple[float, float]:
    """``options["low"]`` / ``options["high"]`` read by gymnasium's own ``maybe_parse_reset_bounds``
    with CartPole-v1's defaults, so that every environment class takes and refuses what
    CartPole-v1 does (a ``ValueError`` for a non-number or ``low > high``, either given alone)."""
    try:
        return utils.maybe_parse_reset_bounds(options, RESET_LOW, RESET_HIGH)
    except ValueError as e:
        raise ValueError(f"invalid options['low'] / options['high']: {e}") from e


class CartPoleEnv(GymDrawn, gym.Env):
    """CartPole-v1 with polebench's Rust plant.

    Spaces, reward (1 per step, 0 for steps taken after termination, with gymnasium's warning),
    termination (``|x| > 2.4`` or ``|theta| > 12°``, strict) and truncation are CartPole-v1's.
    Constructed directly, the environment truncates itself after ``max_episode_steps`` (500);
    ``gym.make("polebench/CartPole-v1")`` leaves that to gymnasium's ``TimeLimit``, as for
    CartPole-v1. ``env.state`` is the float64 state and may be assigned, as in gymnasium.

    ``reset(options={"state": [x, x_dot, theta, theta_dot]})`` starts from exactly that state;
    ``options={"low": l, "high": h}`` changes the uniform bounds, as gymnasium's does.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(self, max_episode_steps: Optional[int] = MAX_EPISODE_STEPS, render_mode: Optional[str] = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"invalid render_mode: {render_mode!r} (expected None, 'human' or 'rgb_array')")
        if max_episode_steps is not None:
            # The bound VectorCartPole takes too, from the Rust side's one declaration.
            max_episode_steps = _core.check_max_episode_steps(max_episode_steps)
        self.render_mode = render_mode
        self._painter: Optional[gym.Env] = None
        self.max_episode_steps = max_episode_steps
        self.x_threshold = X_THRESHOLD
        self.theta_threshold_radians = THETA_THRESHOLD_RADIANS
        self.action_space = spaces.Discrete(2)
        self.observation_space = observation_space()
        self.state: Optional[np.ndarray] = None
        self.steps_beyond_terminated: Optional[int] = None
        self._elapsed_steps = 0

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if options is not None and "state" in options:
            self.state = exact_state(options["state"])
        else:
            low, high = reset_bounds(options)
            self.state = self.np_random.uniform(low=low, high=high, size=(4,))
        self.steps_beyond_terminated = None
        self._elapsed_steps = 0
        return np.array(self.state, dtype=np.float32), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action: {action!r} ({type(action).__name__}); CartPole-v1's actions are 0 and 1")
        if self.state is None:
            raise gym.error.ResetNeeded("Call reset before using step method.")
        self.state, obs, terminated = _core.cartpole_step(self.state, int(action))
        if not terminated:
            reward = 1.0
        elif self.steps_beyond_terminated is None:
            self.steps_beyond_terminated = 0
            reward = 1.0
        else:
            if self.steps_beyond_terminated == 0:
                logger.warn(
                    "step() called after the episode terminated: call reset() first; the steps taken "
                    "after termination earn 0 reward, as in gymnasium's CartPole-v1"
                )
            self.steps_beyond_terminated += 1
            reward = 0.0
        self._elapsed_steps += 1
        truncated = self.max_episode_steps is not None and self._elapsed_steps >= self.max_episode_steps
        return obs, reward, terminated, truncated, {}

    def _gym_env(self) -> Any:
        from gymnasium.envs.classic_control.cartpole import CartPoleEnv as GymCartPole

        return GymCartPole(render_mode=self.render_mode)


def registered_env(**kwargs: Any) -> CartPoleEnv:
    """What ``gym.make("polebench/CartPole-v1")`` builds: the environment without its own clock,
    since ``make`` wraps it in ``TimeLimit`` (500 steps, or ``make``'s ``max_episode_steps``)."""
    return CartPoleEnv(max_episode_steps=None, **kwargs)
