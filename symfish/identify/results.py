"""An identification's results as data: :class:`Fit` (fitted values, errors, correlation) and
:class:`Prediction` (a recording's measured and predicted speed with its band)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Fit", "Prediction"]


@dataclass(frozen=True)
class Fit:
    """An identification: fitted values, standard errors, correlation, residual per recording (RMS, m)."""

    names: tuple[str, ...]
    values: np.ndarray
    std_errors: np.ndarray
    correlation: np.ndarray
    coefficients: np.ndarray
    start: np.ndarray
    residual_rms_m: dict[str, float]
    condition: float
    warnings: tuple[str, ...]
    rollouts: int
    jacobians: int
    seconds: float
    status: str
    history: list[float] = field(default_factory=list)
    start_velocities: list[np.ndarray] = field(default_factory=list)
    #: covariance of ``values`` inflated for correlated frames, and its factor τ (:mod:`~symfish.identify.uncertainty`)
    covariance: np.ndarray | None = None
    inflation: float = 1.0
    #: each recording's simulated head (x, y, ψ) per frame (m, rad) at the fit: its replay at
    #: ``coefficients`` and its ``start_velocities``
    poses: list[np.ndarray] = field(default_factory=list)


@dataclass(frozen=True)
class Prediction:
    """Measured and predicted cruising speed of one recording (m/s), error in %; the prediction's 95 %
    band (low, high) from the coefficient covariance, None without one."""

    file: str
    tail_beat_hz: float
    measured_speed_m_s: float
    predicted_speed_m_s: float
    predicted_speed_low_m_s: float | None = None
    predicted_speed_high_m_s: float | None = None

    @property
    def error_pct(self) -> float:
        """(predicted − measured) / measured × 100."""
        return 100.0 * (self.predicted_speed_m_s - self.measured_speed_m_s) / self.measured_speed_m_s

    def as_dict(self) -> dict:
        """The JSON row of ``symfish predict``."""
        return {
            "file": self.file,
            "tail_beat_hz": self.tail_beat_hz,
            "measured_speed_m_s": self.measured_speed_m_s,
            "predicted_speed_m_s": self.predicted_speed_m_s,
            "predicted_speed_low_m_s": self.predicted_speed_low_m_s,
            "predicted_speed_high_m_s": self.predicted_speed_high_m_s,
            "error_pct": self.error_pct,
        }
