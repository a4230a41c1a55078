"""The elongated-body-theory (EBT) peer: a closed-form cruising speed from the last two markers.

Lighthill's mean thrust at the trailing edge, ``T = ½ m (⟨h_t²⟩ − U² ⟨h_x²⟩)``
(``h`` the tail's lateral excursion, ``h_t`` its speed, ``h_x`` its slope), balanced
against a drag ``κ U²``, gives ``U² = ⟨h_t²⟩ / (⟨h_x²⟩ + 2κ/m)``. The peer
fits two constants on training recordings,

    ``U = √(α ⟨h_t²⟩ / (⟨h_x²⟩ + β))``,

``α`` absorbing the effective mass, ``β`` the drag-to-mass ratio, and predicts
the others. ``h`` is the lateral position of the last marker in the frame of
the mean head axis (quadratic trend removed: the slow heading drift), ``h_x``
the lateral-over-axial offset of the last two markers, both smoothed by a
three-harmonic Fourier fit at the tail-beat frequency; ``h_t`` is that fit's
exact derivative.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from symfish.infra.errors import IdentifyError
from symfish.markers.measured import fourier_basis
from symfish.markers.read import Recording
from symfish.markers.summary import head_track, summarise

__all__ = ["EBTInputs", "EBTPeer", "ebt_inputs", "fit_ebt"]


@dataclass(frozen=True)
class EBTInputs:
    """One recording's ⟨h_t²⟩ (m²/s²), ⟨h_x²⟩ (1) and measured speed (m/s)."""

    file: str
    tail_beat_hz: float
    ht2: float
    hx2: float
    speed_m_s: float


@dataclass(frozen=True)
class EBTPeer:
    """The fitted peer ``U = √(α ⟨h_t²⟩ / (⟨h_x²⟩ + β))``."""

    alpha: float
    beta: float

    def speed(self, x: EBTInputs) -> float:
        """Predicted cruising speed (m/s)."""
        return math.sqrt(self.alpha * x.ht2 / (x.hx2 + self.beta))


def _smooth(t: np.ndarray, v: np.ndarray, f: float) -> tuple[np.ndarray, np.ndarray]:
    """Three-harmonic fit (with a quadratic trend) of v: the periodic part and its time derivative."""
    B = fourier_basis(t, f, 3)
    trend = np.stack([t, t**2], 1)
    c = np.linalg.lstsq(np.concatenate([B, trend], 1), v, rcond=None)[0]
    periodic = B[:, 1:] @ c[1:7]
    w = 2 * math.pi * f
    dB = np.zeros_like(B[:, 1:])
    for k in range(1, 4):
        dB[:, 2 * k - 2] = -k * w * B[:, 2 * k]
        dB[:, 2 * k - 1] = k * w * B[:, 2 * k - 1]
    return periodic, dB @ c[1:7]


def ebt_inputs(rec: Recording) -> EBTInputs:
    """The peer's inputs from the last two markers of a recording."""
    s = summarise(rec)
    track = head_track(rec)
    e = track.axis.mean(axis=0)
    e /= np.linalg.norm(e)
    n = np.array([-e[1], e[0]])
    tip, before = rec.xy[:, -1], rec.xy[:, -2]
    h, h_t = _smooth(rec.t, tip @ n, s.tail_beat_hz)
    slope = ((tip - before) @ n) / np.maximum(np.abs((tip - before) @ e), 1e-6)
    h_x, _ = _smooth(rec.t, slope, s.tail_beat_hz)
    return EBTInputs(rec.file, s.tail_beat_hz, float(np.mean(h_t**2)), float(np.mean(h_x**2)), s.speed_m_s)


def fit_ebt(train: Sequence[EBTInputs]) -> EBTPeer:
    """α, β by least squares of the relative speed error on the training recordings."""
    if len(train) < 2:
        raise IdentifyError("the EBT peer needs two or more training recordings for its two constants")

    def resid(z: np.ndarray) -> np.ndarray:
        peer = EBTPeer(math.exp(z[0]), math.exp(z[1]))
        return np.array([peer.speed(x) / x.speed_m_s - 1 for x in train])

    sol = least_squares(resid, np.array([0.0, math.log(0.1)]), method="lm" if len(train) >= 2 else "trf")
    return EBTPeer(math.exp(sol.x[0]), math.exp(sol.x[1]))
