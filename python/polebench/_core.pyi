"""Type stubs for ``polebench._core``, the Rust extension."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
STATE_BOUND: float

def cartpole_step(
    state: npt.ArrayLike, action: int
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float32], bool]:
    """One CartPole-v1 step: ``(state', observation', terminated)``."""

def lqr(q: Sequence[float], r: float) -> Dict[str, Any]:
    """The LQR design for diagonal ``q`` and ``r``; ``polebench.lqr`` wraps it."""

def load_policy(path: Union[str, PathLike[str]]) -> Policy:
    """A polebench ``.safetensors`` checkpoint as a greedy policy.

    Raises ``FileNotFoundError`` when the file is absent and ``ValueError`` when it is not a
    checkpoint this polebench wrote (the message says what is wrong)."""

class Policy:
    """A loaded checkpoint's greedy policy; ``Policy(path)`` is ``load_policy(path)``."""

    def __init__(self, path: Union[str, PathLike[str]]) -> None: ...
    @property
    def discrete(self) -> bool: ...
    @property
    def action_spec(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def path(self) -> str: ...
    def __call__(self, obs: npt.ArrayLike) -> Union[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """Greedy actions for float32 observations ``(n, 4)``: int64 0/1 for a discrete policy,
        float64 forces (N) for a continuous one."""

class Batch:
    """``num_envs`` CartPole-v1 environments stepped together; ``VectorCartPole`` wraps it."""

    def __init__(self, num_envs: int, autoreset: str = "NextStep", max_steps: Optional[int] = None) -> None: ...
    @property
    def num_envs(self) -> int: ...
    def reset(
        self,
        mask: Optional[npt.NDArray[np.bool_]] = None,
        states: Optional[npt.NDArray[np.float64]] = None,
        low: Optional[float] = None,
        high: Optional[float] = None,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
    ) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.ArrayLike
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        Optional[npt.NDArray[np.float32]],
    ]: ...
    def states(self) -> npt.NDArray[np.float64]: ...

class PlantModel:
    """One of the further plants (``"pendulum"``, ``"acrobot"``, ``"double-cartpole"``; the last
    with ``continuous=True`` for its force input), stepped one state at a time; the single
    environments (``PendulumEnv``, ``AcrobotEnv``, ``DoubleCartPoleEnv``) wrap it."""

    def __init__(self, plant: str, continuous: bool = False, g: Optional[float] = None) -> None:
        """``g``: Pendulum-v1's gravity (gymnasium's argument; 10 m/s² without it)."""
    @property
    def name(self) -> str:
        """The plant as tables name it (``"Pendulum-v1"``)."""
    def step(
        self, state: npt.ArrayLike, action: Union[int, float]
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float32], float, bool]:
        """One step from the float64 ``state``: ``(state', observation', reward, terminated)``.
        ``action`` is an int ``0..n`` for a discrete plant, a float (not NaN; clipped by the
        plant) for a continuous one."""
    def observe(self, state: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """The plant's float32 observation of ``state``, as a step returns it."""

class PlantBatch:
    """``num_envs`` environments of one further plant stepped together under NEXT_STEP (or
    SAME_STEP) autoreset, each with its own numpy generator; ``VectorPendulum``,
    ``VectorAcrobot`` and ``VectorDoubleCartPole`` wrap it."""

    def __init__(
        self,
        plant: str,
        num_envs: int,
        continuous: bool = False,
        max_steps: Optional[int] = None,
        autoreset: str = "NextStep",
        g: Optional[float] = None,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def observation_dim(self) -> int: ...
    def reset(
        self,
        mask: Optional[npt.NDArray[np.bool_]] = None,
        low: Optional[Sequence[float]] = None,
        high: Optional[Sequence[float]] = None,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
    ) -> npt.NDArray[np.float32]:
        """Reseed and restart the environments ``mask`` selects from ``U(low, high)`` per state
        component (the plant's own bounds when not given); every observation, as the plant's
        step observes a state."""
    def step(
        self, actions: npt.ArrayLike
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        Optional[npt.NDArray[np.float32]],
    ]:
        """``actions``: ints for a discrete plant, float64 ``(num_envs,)`` for a continuous one.
        Returns observations, rewards, terminations, truncations and (SAME_STEP only) the final
        observations, NaN in the rows of episodes that did not end."""
    def states(self, index: Optional[Sequence[int]] = None) -> npt.NDArray[np.float64]:
        """The float64 states of the environments ``index`` lists (all without it), one row each."""

def episodes(
    policy: Callable[[npt.NDArray[Any]], npt.ArrayLike],
    starts: npt.NDArray[np.float64],
    max_steps: Optional[int] = None,
    float64_obs: bool = False,
    forces: bool = False,
) -> Tuple[npt.NDArray[np.bool_], npt.NDArray[np.uint32]]:
    """One episode from each start, every live episode advanced together: ``policy`` is called
    once per time step with their observations ``(k, 4)``. Returns ``(survived, steps)``."""

def robustness(
    policy: Callable[[npt.NDArray[Any]], npt.ArrayLike],
    float64_obs: bool = False,
    noisy_episodes: Optional[int] = None,
    noisy_iterations: Optional[int] = None,
    seed: int = 0,
    roa_surviving_points: Optional[int] = None,
    forces: bool = False,
) -> str:
    """The core's robustness profile of ``policy`` as JSON (format ``polebench-profile-1``): every
    axis searched in lockstep in Rust, ``policy`` called once per time step."""

def widened_states(width: float, n: int, seed: int) -> npt.NDArray[np.float64]:
    """The start states ``polebench compare``'s widened sweep uses, ``(n, 4)``."""

def protocol() -> Dict[str, Any]:
    """``polebench compare``'s measurement protocol: bracket, iterations, widths, grid, …"""

def check_profile_options(noisy_episodes: Optional[int] = None, noisy_iterations: Optional[int] = None) -> None:
    """``TypeError`` / ``ValueError`` for a ``profile`` setting outside the command line's bounds."""

def profile_bounds() -> Dict[str, Tuple[int, int]]:
    """``{setting: (min, max)}``, the bounds ``polebench::profile::bounds`` declares."""

def plant_profile(
    policy: Any,
    plant: str,
    episodes: Optional[int] = None,
    roa_points: Optional[int] = None,
    noisy_episodes: Optional[int] = None,
    axes: Optional[Sequence[str]] = None,
    forces: Optional[bool] = None,
    float64_obs: bool = False,
) -> str:
    """``polebench plants``' row of ``policy`` (a checkpoint path or a callable) on a further plant,
    as JSON with ``plants.json``'s keys (``label``, ``seed``, ``nominal``, ``map``, ``profile``)."""

def check_max_episode_steps(value: int) -> int:
    """``value`` if it is an int in ``1..=2**32-1``, else a ``TypeError`` / ``ValueError`` naming it."""

def checked_observations(obs: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``obs`` as float64 ``(n, 4)``, every entry finite, else a ``ValueError`` naming row and column."""
