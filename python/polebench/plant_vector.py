"""``PlantVectorEnv``: ``num_envs`` environments of one of the further plants stepped as one
batch in Rust (``_core.PlantBatch``), one call per step, under gymnasium 1.x's default NEXT_STEP
autoreset or SAME_STEP. Environment ``i`` behaves as ``SyncVectorEnv``'s sub-environment ``i`` over the
plant's single environment: the same steps bit for bit, and the same reset draws from the same
seeds (``reset(seed=s)`` seeds environment ``i`` with ``s + i``).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from .vector import _final_infos, _mask


class PlantVectorEnv(VectorEnv):
    """The vector environment of one plant; subclasses give the plant, the spaces and the
    reading of the reset options."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    plant: str = ""

    def __init__(
        self,
        num_envs: int,
        single_observation_space: spaces.Box,
        single_action_space: spaces.Space,
        max_episode_steps: int,
        *,
        continuous: bool = False,
        g: Optional[float] = None,
        autoreset_mode: Union[AutoresetMode, str] = AutoresetMode.NEXT_STEP,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ValueError(f"invalid render_mode: {render_mode!r} (polebench's vector environments do not render)")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError(
                f"invalid autoreset_mode: {autoreset_mode!r} (this vector environment takes NEXT_STEP or SAME_STEP)"
            )
        self._core = _core.PlantBatch(self.plant, num_envs, continuous, max_episode_steps, mode.value, g)
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self._same_step = mode == AutoresetMode.SAME_STEP
        self.num_envs = self._core.num_envs
        self.render_mode = None
        self.single_observation_space = single_observation_space
        self.single_action_space = single_action_space
        self.observation_space = batch_space(single_observation_space, self.num_envs)
        self.action_space = batch_space(single_action_space, self.num_envs)
        # NEXT_STEP: the environments whose episode ended on the last step (the next step resets them).
        self._ended = np.zeros(self.num_envs, dtype=bool)

    def _bounds(self, options: Dict[str, Any]) -> Tuple[Optional[list], Optional[list]]:
        """``(low, high)`` per state component from the reset options, or ``(None, None)`` for
        the plant's own."""
        return None, None

    def _observed_starts(self, obs: np.ndarray, rows: np.ndarray) -> None:
        """Rewrite the observations of environments ``rows`` that have just been reset, where
        the plant's reference observes a start differently from a step (Acrobot-v1)."""

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        n = self.num_envs
        options = dict(options or {})
        mask = _mask(options.pop("reset_mask", None), n)
        low, high = self._bounds(options)
        obs = self._core.reset(mask, low, high, seed)
        reset = np.ones(n, dtype=bool) if mask is None else mask
        self._observed_starts(obs, np.flatnonzero(reset))
        self._ended[reset] = False
        if isinstance(seed, int):
            super().reset(seed=seed)
        return obs, {}

    def _inputs(self, actions: Any) -> Any:
        """``actions`` as ``PlantBatch.step`` takes them: a discrete space's as given (Rust reads
        and checks them), a box's ``(num_envs, 1)`` floats as float64 ``(num_envs,)``."""
        if not isinstance(self.single_action_space, spaces.Box):
            return actions
        n = self.num_envs
        a = np.asarray(actions)
        if a.dtype.kind not in "fiu":
            raise TypeError(f"invalid actions: dtype {a.dtype} (expected floats of shape ({n}, 1))")
        if a.shape != (n, 1):
            raise ValueError(f"invalid actions: shape {a.shape} (expected ({n}, 1))")
        return np.ascontiguousarray(a.reshape(n), dtype=np.float64)

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        obs, rewards, terminations, truncations, final = self._core.step(self._inputs(actions))
        ended = terminations | truncations
        # The environments this step started anew: those that ended on the last step (NEXT_STEP)
        # or on this one (SAME_STEP).
        started = ended if self._same_step else self._ended
        if started.any():
            self._observed_starts(obs, np.flatnonzero(started))
        if self._same_step:
            return obs, rewards, terminations, truncations, _final_infos(final, ended)
        self._ended = ended
        return obs, rewards, terminations, truncations, {}

    def states(self) -> np.ndarray:
        """Every environment's float64 state, one row each."""
        return self._core.states()

    def render(self) -> None:
        return None
