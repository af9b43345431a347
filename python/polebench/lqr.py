"""``polebench.lqr``: the LQR baseline designed by polebench's own Riccati recursion."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional

import numpy as np

from . import _core


@dataclass(frozen=True)
class LqrResult:
    """A designed LQR for CartPole-v1 about upright (``u = -K·x``, ``x = [x, x_dot, theta, theta_dot]``).

    ``K``, ``P``, ``rho`` and ``sweeps`` are the figures ``polebench lqr --json`` prints for the same
    weights, from the same code.
    """

    K: np.ndarray
    P: np.ndarray
    rho: float
    sweeps: int
    converged: bool
    last_rel_change: float
    predicted_sweeps: Optional[float]
    eigenvalues: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    closed_loop: np.ndarray

    def bang_bang(self, obs: np.ndarray) -> np.ndarray:
        """CartPole-v1 actions from the LQR law on a batch of observations ``(n, 4)``: push +x
        (1) where ``-K·x > 0``, else 0 — polebench's ``LQR bang-bang`` controller."""
        x = _core.checked_observations(obs)
        return (x @ -self.K > 0).astype(np.int64)

    def to_dict(self) -> Dict[str, Any]:
        """Plain Python values, keyed as ``polebench lqr --json`` keys them where it has the key."""
        return {
            "K": self.K.tolist(),
            "P": self.P.tolist(),
            "rho": self.rho,
            "sweeps": self.sweeps,
            "converged": self.converged,
            "last_rel_change": self.last_rel_change,
            "predicted_sweeps": self.predicted_sweeps,
            "eigenvalues": [{"re": z.real, "im": z.imag} for z in self.eigenvalues],
            "Ad": self.Ad.tolist(),
            "Bd": self.Bd.tolist(),
            "closed_loop": self.closed_loop.tolist(),
        }


def _weight(value: Any, what: str) -> np.ndarray:
    """``value`` as a float64 array, or a ``ValueError`` naming the weight."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"invalid {what} weight: {value!r} is not a number or an array of numbers") from e


def lqr(Q: Any = None, R: Any = 1.0) -> LqrResult:
    """Design the LQR for state weight ``Q`` (its diagonal as 4 numbers, or a diagonal 4×4 matrix;
    default the identity) and input weight ``R`` (> 0: a number, or a 1×1 matrix or 1-vector as
    python-control and scipy write the weight of one input).

    Raises ``ValueError`` for a weight the design cannot take (the Rust message says which).
    """
    q = np.ones(4) if Q is None else _weight(Q, "Q")
    if q.shape == (4, 4):
        off = q - np.diag(np.diag(q))
        if np.any(off != 0):
            i, j = np.argwhere(off != 0)[0]
            raise ValueError(f"invalid Q weight: entry ({i}, {j}) is {q[i, j]} (polebench's LQR takes a diagonal Q)")
        q = np.diag(q)
    if q.shape != (4,):
        raise ValueError(f"invalid Q weight: shape {q.shape} (expected 4 diagonal entries or a 4x4 matrix)")
    r = _weight(R, "R")
    if r.shape not in ((), (1,), (1, 1)):
        raise ValueError(f"invalid R weight: shape {r.shape} (CartPole-v1 has one input: a number or a 1x1 matrix)")
    d = _core.lqr([float(v) for v in q], float(r.reshape(())))
    eig = np.array([complex(re, im) for re, im in d.pop("eigenvalues")])
    return LqrResult(eigenvalues=eig, **d)
