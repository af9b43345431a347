"""``AcrobotEnv`` and ``VectorAcrobot``: gymnasium's Acrobot-v1 stepped by polebench's Rust
plant (``plants::acrobot``: the book dynamics, gymnasium's ``rk4``, ``wrap`` and ``bound``, bit
for bit with gymnasium 1.4.0).

gymnasium's reset state is ``uniform(-0.1, 0.1, size=(4,)).astype(np.float32)``, and its reset
observation is taken of that float32 state, so its cos and sin are numpy's float32 ones, not
the C library's float64 ones rounded (they differ in the last bit for some starts). The start's
observation is therefore computed here in numpy exactly as gymnasium computes it
(``reset_observation``), in the single and the vector environment alike; every later
observation is the Rust plant's, of a float64 state, as gymnasium's are.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control import utils

from .plant_env import PlantEnv, check_render_mode
from .plant_vector import PlantVectorEnv

MAX_EPISODE_STEPS = 500
MAX_VEL_1 = 4 * np.pi
MAX_VEL_2 = 9 * np.pi
# Acrobot-v1's uniform reset bounds.
RESET_LOW, RESET_HIGH = -0.1, 0.1


def observation_space() -> spaces.Box:
    high = np.array([1.0, 1.0, 1.0, 1.0, MAX_VEL_1, MAX_VEL_2], dtype=np.float32)
    return spaces.Box(low=-high, high=high, dtype=np.float32)


def reset_observation(state: np.ndarray) -> np.ndarray:
    """gymnasium's ``_get_ob`` of float32 start states (one, or one per row): numpy's float32
    cos and sin, as gymnasium computes them right after a reset."""
    s = np.asarray(state, dtype=np.float32)
    t1, t2, w1, w2 = s[..., 0], s[..., 1], s[..., 2], s[..., 3]
    return np.stack([np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2), w1, w2], axis=-1).astype(np.float32)


def reset_bounds(options: Optional[Dict[str, Any]]) -> Tuple[float, float]:
    """``options["low"]`` / ``options["high"]`` read by gymnasium's ``maybe_parse_reset_bounds``
    with Acrobot-v1's defaults."""
    try:
        return utils.maybe_parse_reset_bounds(options, RESET_LOW, RESET_HIGH)
    except ValueError as e:
        raise ValueError(f"invalid options['low'] / options['high']: {e}") from e


class AcrobotEnv(PlantEnv):
    """Acrobot-v1 with polebench's Rust plant: spaces, reset, step, reward (−1 per step, 0 on
    the goal), termination and observation are gymnasium's. ``env.state`` is
    ``[θ₁, θ₂, θ̇₁, θ̇₂]``: float32 right after a reset and float64 after a step, as in gymnasium.
    As gymnasium's, the environment may be stepped on after the goal."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 15}
    plant = "acrobot"
    gym_name = "Acrobot-v1"

    def __init__(self, max_episode_steps: Optional[int] = MAX_EPISODE_STEPS, render_mode: Optional[str] = None):
        check_render_mode(render_mode, self.metadata["render_modes"])
        super().__init__(max_episode_steps)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(3)
        self.observation_space = observation_space()

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        low, high = reset_bounds(options)
        self._started(self.np_random.uniform(low=low, high=high, size=(4,)).astype(np.float32))
        return reset_observation(self.state), {}

    def _gym_env(self) -> Any:
        from gymnasium.envs.classic_control.acrobot import AcrobotEnv as GymAcrobot

        return GymAcrobot(render_mode=self.render_mode)


def registered_env(**kwargs: Any) -> AcrobotEnv:
    """What ``gym.make("polebench/Acrobot-v1")`` builds: no clock of its own (``TimeLimit``'s)."""
    return AcrobotEnv(max_episode_steps=None, **kwargs)


class VectorAcrobot(PlantVectorEnv):
    """``num_envs`` Acrobot-v1 environments stepped as one batch in Rust; actions ``(num_envs,)``
    ints 0, 1, 2, observations ``(num_envs, 6)``. ``reset`` takes gymnasium's ``seed`` and the
    options ``reset_mask``, ``low`` and ``high``. The observations of starts (at ``reset`` and
    at each autoreset) are computed in numpy as gymnasium's (``reset_observation``)."""

    plant = "acrobot"

    def __init__(self, num_envs: int, *, max_episode_steps: int = MAX_EPISODE_STEPS, **kwargs: Any):
        super().__init__(num_envs, observation_space(), spaces.Discrete(3), max_episode_steps, **kwargs)

    def _bounds(self, options: Dict[str, Any]) -> Tuple[Optional[list], Optional[list]]:
        low, high = reset_bounds(options)
        return [float(low)] * 4, [float(high)] * 4

    def _observed_starts(self, obs: np.ndarray, rows: np.ndarray) -> None:
        if len(rows):
            obs[rows] = reset_observation(self._core.states(rows.tolist()))
