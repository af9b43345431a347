"""What the single environments of the further plants share: the Rust plant step, the clock of
a directly constructed environment, the action checks, and drawing through gymnasium's own
environment of the plant.

Each environment keeps its float64 state in ``self.state`` (assignable, as in gymnasium) and
calls ``_core.PlantModel.step`` once per step; resets are drawn in Python from
``self.np_random`` exactly as gymnasium's own environments draw them.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core


def check_render_mode(render_mode: Optional[str], allowed) -> None:
    if render_mode is not None and render_mode not in allowed:
        shown = ", ".join(repr(m) for m in allowed)
        raise ValueError(f"invalid render_mode: {render_mode!r} (expected None{', ' + shown if shown else ''})")


def box_input(action: Any, space: spaces.Box, plant: str) -> float:
    """The one float of a ``Box(shape=(1,))`` action: an array (or sequence) of one real number,
    not NaN. Values outside the box are left for the plant to clip, as gymnasium's Pendulum-v1
    clips them."""
    lo, hi = float(space.low[0]), float(space.high[0])
    expected = f"expected a float array of shape (1,) in [{lo:g}, {hi:g}], {plant}'s action space"
    try:
        a = np.asarray(action)
    except (TypeError, ValueError) as e:
        raise TypeError(f"invalid action: {action!r} ({expected})") from e
    if a.dtype.kind not in "fiu":
        raise TypeError(f"invalid action: {action!r} has dtype {a.dtype} ({expected})")
    if a.shape != (1,):
        raise ValueError(f"invalid action: {action!r} has shape {a.shape} ({expected})")
    u = float(a[0])
    if math.isnan(u):
        raise ValueError(f"invalid action: {action!r} is NaN ({expected})")
    return u


class GymDrawn:
    """Drawing through gymnasium's own environment of the plant, built on the first ``render``
    (it needs pygame, as gymnasium's does) and handed the state each time. A class using it sets
    ``self._painter = None``, ``self.render_mode`` and ``self.state``."""

    render_mode: Optional[str]
    state: Any
    _painter: Any

    def _gym_env(self) -> Any:
        """gymnasium's own environment of this plant, built to draw it (a plant with render modes
        names it)."""
        raise NotImplementedError(f"{self.gym_name} has no drawing")

    def _paint(self, painter: Any) -> None:
        """Hand gymnasium's environment what it draws: the state (a plant adds what else it reads)."""
        painter.state = self.state

    def render(self) -> Any:
        """gymnasium's own drawing of the current state."""
        if self.render_mode is None:
            return None
        if self._painter is None:
            self._painter = self._gym_env()
        self._paint(self._painter)
        return self._painter.render()

    def close(self) -> None:
        if self._painter is not None:
            self._painter.close()
            self._painter = None


class PlantEnv(GymDrawn, gym.Env):
    """A ``gymnasium.Env`` stepped by one of polebench's Rust plants (``_core.PlantModel``).

    Constructed directly, the environment truncates itself after ``max_episode_steps``; the
    registered ids leave that to gymnasium's ``TimeLimit``, as for gymnasium's own environments.
    """

    plant: str = ""
    gym_name: str = ""

    def __init__(self, max_episode_steps: Optional[int], continuous: bool = False, g: Optional[float] = None):
        if max_episode_steps is not None:
            max_episode_steps = _core.check_max_episode_steps(max_episode_steps)
        self.max_episode_steps = max_episode_steps
        self._model = _core.PlantModel(self.plant, continuous, g)
        self.state: Optional[np.ndarray] = None
        self._elapsed_steps = 0
        self._painter: Any = None

    def _input(self, action: Any) -> Any:
        """The action as ``PlantModel.step`` takes it: an int for a discrete space (checked with
        the space's own ``contains``, as CartPoleEnv checks it), a float for a box."""
        space = self.action_space
        if isinstance(space, spaces.Discrete):
            if not space.contains(action):
                raise ValueError(
                    f"invalid action: {action!r} ({type(action).__name__}); {self.gym_name}'s actions are "
                    f"the ints 0 to {space.n - 1}"
                )
            return int(action)
        return box_input(action, space, self.gym_name)

    def _step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool]:
        """One plant step: ``(obs, reward, terminated, truncated)``, the state kept."""
        u = self._input(action)
        if self.state is None:
            raise gym.error.ResetNeeded("Call reset before using step method.")
        self.state, obs, reward, terminated = self._model.step(self.state, u)
        self._elapsed_steps += 1
        truncated = self.max_episode_steps is not None and self._elapsed_steps >= self.max_episode_steps
        return obs, reward, terminated, truncated

    def _started(self, state: np.ndarray) -> None:
        self.state = state
        self._elapsed_steps = 0

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated = self._step(action)
        return obs, reward, terminated, truncated, {}
