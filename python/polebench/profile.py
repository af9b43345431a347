"""``polebench.profile``: how large a disturbance a policy survives, measured as ``polebench
compare`` measures it, for any Python callable.

Today's figures (the robustness profile of model mismatch, noise, delay and pushes comes with
the core's batched profile): the critical θ̇₀, ẋ₀ and θ₀ — each a bisection from the exact origin
over ``compare``'s bracket and iteration count, survive = no termination in 500 steps — the
widened-start failures on ``compare``'s own start states, and the 2-D region of attraction over
(θ̇₀, ẋ₀). Episodes are batched: the policy is called once per time step with the observations of
every live episode (the bisections of the three axes advance in lockstep).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from . import _core

AXES = {"theta_dot": 3, "x_dot": 1, "theta": 2}

PolicyLike = Union[Callable[[np.ndarray], Any], str, "os.PathLike[str]"]


@dataclass(frozen=True)
class Bisection:
    """One axis: the largest value found to survive (``None`` when the bracket is not valid:
    its low end fails or its high end survives) and the final interval ``[lo, hi]``."""

    axis: str
    bracket: tuple
    iterations: int
    critical: Optional[float]
    lo: float
    hi: float


@dataclass(frozen=True)
class Profile:
    """A policy's figures; ``to_dict()`` gives plain Python values."""

    theta_dot: Bisection
    x_dot: Bisection
    theta: Bisection
    #: width → failures out of ``widened_episodes`` (velocities from U(−w, w)).
    widened_failures: Dict[float, int]
    widened_episodes: int
    #: Grid values, for both θ̇₀ (columns) and ẋ₀ (rows).
    roa_values: np.ndarray
    #: ``roa[j, i]``: the episode from ẋ₀ = values[j], θ̇₀ = values[i] survives 500 steps.
    roa: np.ndarray = field(repr=False)

    @property
    def roa_area(self) -> float:
        """Surviving grid points times the cell area, (rad/s)·(m/s)."""
        v = self.roa_values
        cell = (v[1] - v[0]) ** 2
        return float(self.roa.sum() * cell)

    def to_dict(self) -> Dict[str, Any]:
        return {
            "critical_theta_dot0": self.theta_dot.critical,
            "critical_x_dot0": self.x_dot.critical,
            "critical_theta0": self.theta.critical,
            "bisections": {b.axis: {**vars(b), "bracket": list(b.bracket)} for b in (self.theta_dot, self.x_dot, self.theta)},
            "widened_failures": {str(w): f for w, f in self.widened_failures.items()},
            "widened_episodes": self.widened_episodes,
            "roa_values": self.roa_values.tolist(),
            "roa": self.roa.astype(int).tolist(),
            "roa_surviving_points": int(self.roa.sum()),
            "roa_area": self.roa_area,
        }


def _as_callable(policy: PolicyLike) -> Callable[[np.ndarray], Any]:
    if isinstance(policy, (str, os.PathLike)):
        return _core.load_policy(policy)
    if not callable(policy):
        raise ValueError(f"invalid policy: {type(policy).__name__} (expected a callable or a checkpoint path)")
    return policy


def _on_axis(index: int, values: List[float]) -> np.ndarray:
    s = np.zeros((len(values), 4))
    s[:, index] = values
    return s


def _bisect_all(policy, proto, float64_obs: bool) -> Dict[str, Bisection]:
    """``basin::bisect_with`` for every axis at once: one batch of episodes per round."""
    lo0, hi0 = proto["bracket"]
    names = list(AXES)
    idx = [AXES[a] for a in names]
    ends = np.vstack([_on_axis(i, [lo0, hi0]) for i in idx])
    ok, _ = _core.episodes(policy, ends, proto["max_steps"], float64_obs)
    valid = [bool(ok[2 * k]) and not bool(ok[2 * k + 1]) for k in range(len(names))]
    lo, hi = [lo0] * len(names), [hi0] * len(names)
    live = [k for k in range(len(names)) if valid[k]]
    for _ in range(proto["iterations"] if live else 0):
        mids = [0.5 * (lo[k] + hi[k]) for k in live]
        starts = np.vstack([_on_axis(idx[k], [m]) for k, m in zip(live, mids)])
        ok, _ = _core.episodes(policy, starts, proto["max_steps"], float64_obs)
        for k, m, survived in zip(live, mids, ok):
            if survived:
                lo[k] = m
            else:
                hi[k] = m
    return {
        a: Bisection(a, tuple(proto["bracket"]), proto["iterations"] if valid[k] else 0,
                     lo[k] if valid[k] else None, lo[k], hi[k])
        for k, a in enumerate(names)
    }


def profile(policy: PolicyLike, *, float64_obs: bool = False) -> Profile:
    """Measure ``policy`` — a callable mapping float32 observations ``(n, 4)`` to actions ``(n,)``
    (ints 0/1, or floats as forces in newtons), or a polebench checkpoint path — on the exact
    CartPole-v1 plant with ``polebench compare``'s protocol.

    ``float64_obs=True`` hands the policy the float64 states instead (what polebench's own LQR
    controller reads; a float32 observation rounds the state before the policy sees it).
    """
    fn = _as_callable(policy)
    proto = _core.protocol()
    b = _bisect_all(fn, proto, float64_obs)
    n, seed = proto["widened_episodes"], proto["state_seed"]
    widened: Dict[float, int] = {}
    for w in proto["widths"]:
        ok, _ = _core.episodes(fn, _core.widened_states(w, n, seed), proto["max_steps"], float64_obs)
        widened[w] = int(n - ok.sum())
    values = np.array(proto["roa_values"])
    td, xd = np.meshgrid(values, values)  # rows ẋ₀, columns θ̇₀
    grid = np.zeros((values.size**2, 4))
    grid[:, 1], grid[:, 3] = xd.ravel(), td.ravel()
    ok, _ = _core.episodes(fn, grid, proto["max_steps"], float64_obs)
    return Profile(b["theta_dot"], b["x_dot"], b["theta"], widened, n, values, ok.reshape(values.size, values.size))
