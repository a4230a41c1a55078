"""Coefficient covariance for correlated frame residuals, and 95 % bands on predicted speeds.

**Covariance.** The least-squares covariance ``σ² (JᵀJ)⁻¹`` (``σ² = |r|²/(m − p)``)
treats the m frame residuals as independent. They are not: the head's
along-axis distance and its detrended yaw are smooth in time (the distance
residual is a running sum), so the data hold fewer independent samples
than frames. Each residual block (one recording's distance part, one
recording's yaw part) gets its integrated autocorrelation time
``τ_b = 1 + 2 Σ_k ρ_k`` (ρ the block's sample autocorrelation, summed by
Geyer's initial positive sequence: pairs ``ρ_2i + ρ_2i+1`` while they are
positive), the effective sample size of the block being ``n_b / τ_b``. The
covariance is inflated by ``τ``, the ``|r_b|²``-weighted mean of the
blocks' ``τ_b`` (the blocks that make σ² weigh most): ``Σ = τ σ² (JᵀJ)⁻¹``.

**Speed band.** The predicted cruising speed ``U`` is the least-squares slope
of the simulated along-axis distance ``s(t)`` (:func:`symfish.markers.summary.track_speed`),
so ``∂U/∂c = w · ∂s/∂c`` with ``w_k = (t_k − t̄) / Σ(t − t̄)²`` and ``∂s/∂c``
the distance rows of the replay's exact Jacobian (:func:`symfish.identify.track.run_case`).
Delta method: ``var U = ∇U Σ ∇Uᵀ``; the 95 % band is ``U ± 1.96 √var U``.
It carries the coefficients' uncertainty only, not the model's missing
physics (which the held-out errors measure).
"""

from __future__ import annotations

from collections.abc import Sequence
from statistics import NormalDist

import numpy as np

__all__ = ["autocorrelation_time", "inflated_covariance", "speed_gradient", "speed_band", "Z95"]

Z95 = NormalDist().inv_cdf(0.975)  #: the standard normal's 97.5 % quantile (two-sided 95 %)


def autocorrelation_time(x: np.ndarray) -> float:
    """Integrated autocorrelation time (frames, ≥ 1) of a series (module docstring)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    if n < 4 or not np.any(x):
        return 1.0
    spec = np.fft.rfft(x, n=2 * n)
    acf = np.fft.irfft(spec * np.conj(spec))[:n]
    rho = acf / acf[0]
    pairs = rho[: n - n % 2].reshape(-1, 2).sum(axis=1)  # Γ_i = ρ_2i + ρ_2i+1, Γ_0 includes ρ_0 = 1
    stop = int(np.argmax(pairs <= 0)) if np.any(pairs <= 0) else pairs.size
    return float(max(1.0, -1.0 + 2.0 * pairs[:stop].sum()))


def inflated_covariance(J: np.ndarray, r: np.ndarray, blocks: Sequence[np.ndarray]) -> tuple[np.ndarray, float]:
    """``(τ σ² (JᵀJ)⁺, τ)`` over every parameter of J; ``blocks`` partition r (module docstring)."""
    m, p = J.shape
    sigma2 = float(r @ r) / max(1, m - p)
    weights = np.array([float(b @ b) for b in blocks])
    taus = np.array([autocorrelation_time(b) for b in blocks])
    tau = float(weights @ taus / weights.sum()) if weights.sum() > 0 else 1.0
    return tau * sigma2 * np.linalg.pinv(J.T @ J), tau


def speed_gradient(t: np.ndarray, ds_dc: np.ndarray) -> np.ndarray:
    """∂U/∂c (per coefficient, m/s per unit) of the slope of s(t), from ∂s/∂c (N × k)."""
    dt = np.asarray(t, dtype=float) - np.mean(t)
    return (dt / (dt @ dt)) @ np.asarray(ds_dc, dtype=float)


def speed_band(speed: float, gradient: np.ndarray, covariance: np.ndarray, z: float = Z95) -> tuple[float, float]:
    """(low, high) of ``speed ± z √(∇U Σ ∇Uᵀ)`` (m/s)."""
    g = np.asarray(gradient, dtype=float)
    half = z * float(np.sqrt(max(0.0, g @ np.asarray(covariance, dtype=float) @ g)))
    return speed - half, speed + half
