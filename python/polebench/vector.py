"""``VectorCartPole``: ``num_envs`` CartPole-v1 environments stepped as one batch in Rust.

One ``step`` call is one call into Rust, which steps every environment (with the GIL released
for large batches) and writes observations, rewards and flags into fresh numpy arrays: no Python
loop over the environments. Sub-environment ``i`` behaves exactly as ``SyncVectorEnv`` over gymnasium's
CartPole-v1 would: the same dynamics bit for bit, and the same reset draws from the same seed
(``reset(seed=s)`` seeds environment ``i`` with ``s + i``; each draws from numpy's PCG64, which
the Rust side re-creates).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from .env import MAX_EPISODE_STEPS, exact_state, observation_space, reset_bounds


def _mask(value: Any, n: int) -> Optional[np.ndarray]:
    """``options["reset_mask"]``, checked as ``SyncVectorEnv`` checks it (same exception types)."""
    if value is None:
        return None
    if not isinstance(value, np.ndarray):
        raise TypeError(f"invalid options['reset_mask']: a {type(value).__name__} (need a numpy bool array of shape ({n},))")
    if value.shape != (n,):
        raise ValueError(f"invalid options['reset_mask']: shape {value.shape} (need ({n},))")
    if value.dtype != np.bool_:
        raise TypeError(f"invalid options['reset_mask']: dtype {value.dtype} (need bool)")
    if not value.any():
        raise ValueError("invalid options['reset_mask']: no True entry (need at least one environment to reset)")
    return np.ascontiguousarray(value)


def _states(value: Any, n: int) -> np.ndarray:
    """``options["state"]``: 4 finite floats for every environment, or one row per environment."""
    try:
        raw = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"invalid options['state']: {value!r} (expected 4 finite floats, or an array ({n}, 4))") from e
    if raw.ndim < 2:
        raw = np.broadcast_to(exact_state(raw), (n, 4))
    return np.ascontiguousarray(raw)


class VectorCartPole(VectorEnv):
    """``num_envs`` CartPole-v1 environments as one ``gymnasium.vector.VectorEnv``.

    ``autoreset_mode`` is gymnasium 1.x's default, ``AutoresetMode.NEXT_STEP``: the step after an
    episode ends ignores that environment's action and returns its new start with reward 0 and
    both flags false. ``SAME_STEP`` (reset at once, the last observation in
    ``infos["final_obs"]``) and ``DISABLED`` are also available, with ``SyncVectorEnv``'s info
    layout.

    ``reset`` takes gymnasium's ``seed`` (``None``, an int ``s`` giving environment ``i`` the seed
    ``s + i``, or one seed per environment) and ``options``: ``"reset_mask"`` (reset only those),
    ``"state"`` (exact starts: 4 floats for every environment, or ``(num_envs, 4)``), and
    ``"low"`` / ``"high"`` (uniform bounds), read and checked as CartPole-v1's ``reset`` reads
    them (gymnasium's own ``maybe_parse_reset_bounds``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        *,
        autoreset_mode: Union[AutoresetMode, str] = AutoresetMode.NEXT_STEP,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ValueError(f"invalid render_mode: {render_mode!r} (polebench.VectorCartPole does not render)")
        mode = AutoresetMode(autoreset_mode)
        # Every environment starts with fresh OS entropy, as an unseeded gymnasium env does; the
        # Rust side checks num_envs and max_episode_steps and seeds all of them in one call.
        self._core = _core.Batch(num_envs, mode.value, max_episode_steps)
        self.num_envs = self._core.num_envs
        self.render_mode = None
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.single_observation_space = observation_space()
        self.single_action_space = spaces.Discrete(2)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._same_step = mode == AutoresetMode.SAME_STEP

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        n = self.num_envs
        options = dict(options or {})
        mask = _mask(options.pop("reset_mask", None), n)
        if "state" in options:
            states, low, high = _states(options["state"], n), None, None
        else:
            states, (low, high) = None, reset_bounds(options)
        obs = self._core.reset(mask, states, low, high, seed)
        if isinstance(seed, int):
            super().reset(seed=seed)
        return obs, {}

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        obs, rewards, terminations, truncations, final = self._core.step(actions)
        if not self._same_step:
            return obs, rewards, terminations, truncations, {}
        return obs, rewards, terminations, truncations, _final_infos(final, terminations | truncations)

    def states(self) -> np.ndarray:
        """Every environment's float64 state ``[x, x_dot, theta, theta_dot]``, shape ``(num_envs, 4)``."""
        return self._core.states()

    def render(self) -> None:
        return None


def _final_infos(final: np.ndarray, ended: np.ndarray) -> Dict[str, Any]:
    """``SyncVectorEnv``'s SAME_STEP infos: ``final_obs`` as an object array with a mask, and an
    empty ``final_info`` (CartPole-v1's infos are empty) with the same mask."""
    if not ended.any():
        return {}
    final_obs = np.full(len(ended), None, dtype=object)
    for i in np.flatnonzero(ended):
        final_obs[i] = final[i]
    return {"final_obs": final_obs, "_final_obs": ended.copy(), "final_info": {}, "_final_info": ended.copy()}
