"""The unconstrained recursive fit of the chain to a midline (NumPy, all samples at once).

From joint 1 (fixed with the head at ``(ℓ_head, 0)`` in the wave frame, see
:mod:`symfish.gait.chain`) each next joint, and the tail tip, is put on the
midline at the segment's length: the intersection of the circle
``|p − p_i| = ℓ_i`` with ``y = h(x, t)``, by Newton's method on
``g(x) = (x − x_i)² + (h(x) − y_i)² − ℓ_i²`` until the step is below
``tol_m``; joint angles are the differences of successive segment angles.
:mod:`symfish.gait.motion` builds the same fit symbolically (CasADi).
"""

from __future__ import annotations

import numpy as np

from symfish.errors import GaitError, Problem
from symfish.gait.chain import PlanarChain, planar_chain
from symfish.model import FishModel
from symfish.waves import Wave

__all__ = ["fit_closed_form"]


def fit_closed_form(model: FishModel | PlanarChain, wave: Wave, t: np.ndarray,
                    tol_m: float = 1e-15, max_iter: int = 60) -> np.ndarray:
    """Unconstrained recursive fit: joint angles ``(N, n)`` (rad) at times ``t`` (s)."""
    chain = model if isinstance(model, PlanarChain) else planar_chain(model)
    ta = np.atleast_1d(np.asarray(t, dtype=float))
    if not np.isfinite(ta).all():
        raise GaitError("IK needs finite times", [Problem("t", "non-finite", "finite (s)")])
    x, y = np.full(ta.shape, chain.head_length_m), np.zeros(ta.shape)
    phi_prev, q = np.zeros(ta.shape), []
    for i, length in enumerate(chain.lengths_m):
        xn = x + length / np.sqrt(1 + ((wave.h(x + length, ta) - y) / length) ** 2)
        for _ in range(max_iter):
            d = wave.derivatives(xn, ta)
            g = (xn - x) ** 2 + (d.h - y) ** 2 - length**2
            step = g / (2 * (xn - x) + 2 * (d.h - y) * d.h_x)
            xn = np.clip(xn - step, x + 1e-6 * length, x + length)
            if np.max(np.abs(step)) < tol_m:
                break
        _check_reached(wave, ta, xn, x, y, length, i)
        phi = np.arctan2(wave.h(xn, ta) - y, xn - x)
        q.append(phi - phi_prev - chain.theta_offset_rad[i])
        x, y, phi_prev = x + length * np.cos(phi), y + length * np.sin(phi), phi
    return np.stack(q, axis=-1)


def _check_reached(wave: Wave, t: np.ndarray, xn: np.ndarray, x: np.ndarray, y: np.ndarray,
                   length: float, i: int) -> None:
    """GaitError when the joint found is not on the midline at the segment's length."""
    miss = np.abs(np.hypot(xn - x, wave.h(xn, t) - y) - length)
    if not np.all(miss <= 1e-9 * length):
        k = int(np.argmax(np.where(np.isfinite(miss), miss, np.inf)))
        raise GaitError(f"segment {i + 1} of the chain cannot reach the midline",
                        [Problem("t", float(t[k]), "a midline the chain can follow "
                                 "(smaller amplitude or slope)")])
