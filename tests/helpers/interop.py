"""Shared helpers of the interop tests: symfish's water-off dynamics at random states."""

from __future__ import annotations

import numpy as np

from symfish.model import FishModel
from tests.helpers.derive import compiled, evaluate

__all__ = ["relative", "random_states", "symfish_terms"]


def relative(ours: np.ndarray, ref: np.ndarray) -> float:
    """``max|ours − ref| / max|ref|``."""
    return float(np.max(np.abs(np.asarray(ours) - ref)) / np.max(np.abs(ref)))


def random_states(model: FishModel, n: int, seed: int):
    """``n`` random (q, dq, ddq): angles uniform in ±π, base positions in ±0.3 m, rates N(0, 1)."""
    rng = np.random.default_rng(seed)
    n_position = 2 if model.base == "planar" else 3
    for _ in range(n):
        q = rng.uniform(-np.pi, np.pi, model.n_q)
        q[:n_position] *= 0.3
        yield q, rng.normal(size=model.n_q), rng.normal(size=model.n_q)


def symfish_terms(model: FishModel, q, dq, ddq) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """symfish's water-off D(q), h + c and τ (RNEA)."""
    dyn = compiled(model, water=False)
    return (
        evaluate(dyn.mass_matrix, q),
        evaluate(dyn.bias, q, dq).ravel(),
        evaluate(dyn.inverse_dynamics, q, dq, ddq).ravel(),
    )
