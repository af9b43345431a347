"""``polebench.profile(policy, plant=…)`` on the further plants (Pendulum-v1, Acrobot-v1, the double
cart-pole): the row ``polebench plants`` writes into ``RUNS/plants.json`` for each controller,
measured by the same Rust code (``polebench::plants_study``).

The row's figures keep ``plants.json``'s keys: ``nominal`` (return over the reset episodes, how
many met the plant's goal, the time to the goal as a Kaplan–Meier median with its band),
``map`` (the region of attraction: its grid rows, surviving points, area, mirror mismatches)
and ``profile`` (every axis of the robustness profile with its figure, verdict and protocol).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from . import _core

#: The plants this module measures beside the cart-pole, by their ``--plant`` names.
PLANTS = ("pendulum", "acrobot", "double-cartpole")


@dataclass(frozen=True)
class PlantProfile:
    """One controller's figures on a further plant, as ``plants.json`` holds its row;
    ``to_dict()`` gives that row (``label``, ``seed``, ``nominal``, ``map``, ``profile``)."""

    plant: str
    label: str
    #: The checkpoint's training seed (``None`` for a Python callable).
    seed: Optional[int]
    nominal: Dict[str, Any]
    map: Dict[str, Any] = field(repr=False)
    profile: Dict[str, Any] = field(repr=False)

    @property
    def figures(self) -> Dict[str, Optional[float]]:
        """Axis id → figure (``None`` when the nominal end already failed)."""
        return {a["id"]: a["value"] for a in self.profile["axes"]}

    @property
    def roa_area(self) -> float:
        """The region of attraction's area on the plant's grid (surviving points × cell area)."""
        return self.map["area"]

    def to_dict(self) -> Dict[str, Any]:
        return {"label": self.label, "seed": self.seed, "nominal": self.nominal, "map": self.map, "profile": self.profile}

    def to_json(self) -> str:
        return json.dumps(self.to_dict())


def measure(
    policy: Any,
    plant: str,
    *,
    episodes: Optional[int],
    roa_points: Optional[int],
    noisy_episodes: Optional[int],
    axes: Optional[List[str]],
    forces: Optional[bool],
    float64_obs: bool,
) -> PlantProfile:
    """``policy``'s row on ``plant`` (see ``polebench.profile``)."""
    row = json.loads(_core.plant_profile(policy, plant, episodes, roa_points, noisy_episodes, axes, forces, float64_obs))
    return PlantProfile(plant, row["label"], row["seed"], row["nominal"], row["map"], row["profile"])
