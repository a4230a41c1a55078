"""A recording's body motion as data: :class:`MeasuredGait` (joint-angle Fourier series) and
its basis :func:`fourier_basis`, as :func:`symfish.markers.gait.measured_gait` fits them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symfish.infra.errors import MarkerError

__all__ = ["MeasuredGait", "fourier_basis"]


def fourier_basis(t: np.ndarray, f: float, order: int) -> np.ndarray:
    """Columns ``1, cos ωt, sin ωt, …, cos Kωt, sin Kωt`` (N×(2K+1)), ω = 2πf."""
    w = 2 * math.pi * f * np.asarray(t, dtype=float)[:, None]
    cols = [np.ones((w.shape[0], 1))]
    for k in range(1, order + 1):
        cols += [np.cos(k * w), np.sin(k * w)]
    return np.concatenate(cols, axis=1)


@dataclass(frozen=True)
class MeasuredGait:
    """A recording's body motion as joint-angle Fourier series.

    ``coeffs`` (n × (2K+1), rad) in :func:`fourier_basis` order; residuals (mm):
    ``residual_mm`` of the series (the gait a swim replays), ``frame_residual_mm``
    of the per-frame chain fit, ``midline_residual_mm`` of the per-frame cubic;
    ``residual_by_order_mm`` for K = 1…max_order; ``q_frames`` the per-frame angles.
    """

    file: str
    f_hz: float
    order: int
    coeffs: np.ndarray
    residual_mm: float
    frame_residual_mm: float
    midline_residual_mm: float
    residual_by_order_mm: tuple[float, ...]
    t: np.ndarray
    q_frames: np.ndarray

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return int(self.coeffs.shape[0])

    def angles(self, t: np.ndarray) -> np.ndarray:
        """Joint angles (N×n, rad) of the series at times t (s)."""
        return fourier_basis(t, self.f_hz, self.order) @ self.coeffs.T

    def params(self, order: int | None = None) -> np.ndarray:
        """The :func:`fourier_motion` parameter vector, padded with zero harmonics up to ``order``."""
        K = self.order if order is None else int(order)
        if K < self.order:
            raise MarkerError(f"{self.file}: gait order {self.order} does not fit a motion of order {K}")
        c = np.zeros((self.n_joints, 2 * K + 1))
        c[:, : self.coeffs.shape[1]] = self.coeffs
        return np.concatenate([[self.f_hz], c.T.ravel()])
