"""``polebench.profile``: how large a disturbance a policy survives, measured as ``polebench
compare`` measures it, for any Python callable.

Every episode runs in Rust (``polebench::basin`` and ``polebench::profile``, the code behind the
CLI): the critical θ̇₀, ẋ₀ and θ₀ — each a bisection from the exact origin over ``compare``'s
bracket and iteration count, survive = no termination in 500 steps — the widened-start failures on
``compare``'s own start states, the 2-D region of attraction over (θ̇₀, ẋ₀), and the robustness
profile: pole length, pole mass, cart mass and gravity scaled both ways, the force fraction, the
action delay, the sensor noise σ and the push size at which half of 200 episodes survive, each with
its protocol. Episodes are batched: the policy is called once per time step with the observations
of every live episode (all axes of the profile advance in lockstep).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from . import _core, plant_profile
from .plant_profile import PLANTS, PlantProfile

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
    #: The core's robustness profile (``polebench-profile-1``): ``axes`` with each figure, its
    #: verdict, bracket ends and protocol; ``roa``; ``cost``.
    robustness: Dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def figures(self) -> Dict[str, Optional[float]]:
        """Axis id → figure (``None`` when the nominal end already failed)."""
        return {a["id"]: a["value"] for a in self.robustness.get("axes", [])}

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
            "profile": self.robustness,
        }


def _as_callable(policy: PolicyLike) -> Callable[[np.ndarray], Any]:
    if isinstance(policy, (str, os.PathLike)):
        return _core.load_policy(policy)
    if not callable(policy):
        raise ValueError(f"invalid policy: {type(policy).__name__} (expected a callable or a checkpoint path)")
    return policy


def _bisection(axis: Dict[str, Any], name: str) -> Bisection:
    """The profile's record of an initial-state axis as ``basin::Bisection`` writes it."""
    bracket = tuple(axis["bracket"])
    if axis["verdict"] == "found":
        return Bisection(name, bracket, axis["halvings"], axis["survived"], axis["survived"], axis["failed"])
    return Bisection(name, bracket, 0, None, bracket[0], bracket[1])


def profile(
    policy: PolicyLike,
    *,
    plant: str = "cartpole",
    float64_obs: bool = False,
    noisy_episodes: Optional[int] = None,
    noisy_iterations: Optional[int] = None,
    forces: Optional[bool] = None,
    episodes: Optional[int] = None,
    roa_points: Optional[int] = None,
    axes: Optional[List[str]] = None,
) -> Union[Profile, PlantProfile]:
    """Measure ``policy`` — a callable mapping float32 observations ``(n, 4)`` to actions ``(n,)``,
    or a polebench checkpoint path — on the exact CartPole-v1 plant with ``polebench compare``'s
    protocol.

    ``plant="pendulum"``, ``"acrobot"`` or ``"double-cartpole"`` measures it as ``polebench plants``
    measures each controller instead, and returns a :class:`PlantProfile` (that command's row of
    ``plants.json``). ``policy`` is then a checkpoint trained on that plant (another plant's is
    refused) or a callable from the plant's float32 observation ``(n, obs_dim)`` (Pendulum-v1's
    ``[cos θ, sin θ, θ̇]``, Acrobot-v1's six components, the double cart-pole's state) to its
    actions: float torques for Pendulum-v1, integers 0..2 for Acrobot-v1, 0/1 for the double
    cart-pole (float forces with ``forces=True``). ``episodes`` (reset episodes, default 100),
    ``roa_points`` (grid points per axis, default 41), ``noisy_episodes`` (default 64) and
    ``axes`` (profile axis ids, default every axis the plant has) take ``plants``' bounds.

    The actions are CartPole-v1's integers 0/1; a float answer is refused, since 0.0 and 1.0 read
    as forces would be nearly no push at all. ``forces=True`` declares a policy that answers float
    forces in newtons instead (a loaded continuous checkpoint is one by default).
    ``float64_obs=True`` hands the policy the float64 states instead (what polebench's own LQR
    controller reads; a float32 observation rounds the state before the policy sees it).
    ``noisy_episodes`` / ``noisy_iterations``: episodes per test and halvings of the sensor-noise
    and push axes (``compare``'s defaults: 200 and 12), within the command line's bounds
    (``polebench._core.profile_bounds()``), checked before any episode runs.
    """
    if not isinstance(plant, str):
        raise TypeError(f"invalid plant: {plant!r} (expected one of cartpole, {', '.join(PLANTS)})")
    if plant != "cartpole":
        if noisy_iterations is not None:
            raise ValueError(f"invalid noisy_iterations: {noisy_iterations!r} for {plant} (the cart-pole's setting; plants measure with its default)")
        return plant_profile.measure(
            policy, plant, episodes=episodes, roa_points=roa_points, noisy_episodes=noisy_episodes,
            axes=axes, forces=forces, float64_obs=float64_obs,
        )
    for key, value in (("episodes", episodes), ("roa_points", roa_points), ("axes", axes)):
        if value is not None:
            raise ValueError(f"invalid {key}: {value!r} for cartpole (compare's protocol fixes it; the setting is the further plants')")
    _core.check_profile_options(noisy_episodes, noisy_iterations)
    fn = _as_callable(policy)
    if forces is None:
        forces = isinstance(fn, _core.Policy) and not fn.discrete
    if not isinstance(forces, bool) or not isinstance(float64_obs, bool):
        raise TypeError(f"invalid forces / float64_obs: {forces!r} / {float64_obs!r} (each True or False)")
    proto = _core.protocol()
    n, seed = proto["widened_episodes"], proto["state_seed"]
    widened: Dict[float, int] = {}
    for w in proto["widths"]:
        ok, _ = _core.episodes(fn, _core.widened_states(w, n, seed), proto["max_steps"], float64_obs, forces)
        widened[w] = int(n - ok.sum())
    values = np.array(proto["roa_values"])
    td, xd = np.meshgrid(values, values)  # rows ẋ₀, columns θ̇₀
    grid = np.zeros((values.size**2, 4))
    grid[:, 1], grid[:, 3] = xd.ravel(), td.ravel()
    ok, _ = _core.episodes(fn, grid, proto["max_steps"], float64_obs, forces)
    robust = json.loads(
        _core.robustness(fn, float64_obs, noisy_episodes, noisy_iterations, 0, int(ok.sum()), forces)
    )
    axes = {a["id"]: a for a in robust["axes"]}
    b = {name: _bisection(axes[key], name) for name, key in (("theta_dot", "theta_dot0"), ("x_dot", "x_dot0"), ("theta", "theta0"))}
    return Profile(b["theta_dot"], b["x_dot"], b["theta"], widened, n, values, ok.reshape(values.size, values.size), robust)
