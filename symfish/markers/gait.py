"""Measured-kinematics gait: per-frame joint angles → a periodic truncated Fourier series.

Each joint angle of :func:`symfish.markers.midline.frame_angles` is fitted by
least squares with ``q_j(t) = a_j0 + Σ_{k=1..K} a_jk cos(2πkft) + b_jk sin(2πkft)``
at the recording's measured tail-beat frequency ``f`` (time from the first
frame). The order ``K`` (1…``max_order``) is the smallest whose residual is
within ``tolerance`` (5 %) of the best order's: the residual is the RMS
distance (mm) of the measured tail markers (offsets removed) to the chain
drawn with the series' angles (:func:`~symfish.markers.midline.polyline_distance`).

:func:`fourier_motion` is the same series as a CasADi Function
``(t, p) → (q, dq, ddq)`` with ``p = (f, a_·0, a_·1, b_·1, …, a_·K, b_·K)``
(joint-major within each harmonic), the joint-motion signature of
the ``motion`` of a :class:`symfish.swim.spec.SwimSpec`: a swim replays the recording's body
motion, and is differentiable in t and in the coefficients.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from symfish.gait.chain import planar_chain
from symfish.infra.errors import BadValue, MarkerError
from symfish.markers.measured import MeasuredGait, fourier_basis
from symfish.markers.midline import chain_polyline, frame_angles, polyline_distance
from symfish.markers.read import Recording
from symfish.markers.summary import summarise
from symfish.model.fish import FishModel

__all__ = ["measured_gait", "fourier_motion"]


def _rms_mm(d: np.ndarray) -> float:
    return float(np.sqrt(np.mean(d**2)) * 1000)


def measured_gait(
    rec: Recording, model: FishModel, max_order: int = 6, tolerance: float = 0.05, f_hz: float | None = None
) -> MeasuredGait:
    """Fit the joint-angle series of ``rec`` for ``model`` (module docstring).

    ``f_hz`` defaults to the measured tail-beat frequency (:func:`summarise`).
    """
    if not 1 <= max_order <= 20:
        raise MarkerError("invalid Fourier order", [BadValue("max_order", max_order, "1 to 20")])
    f = summarise(rec).tail_beat_hz if f_hz is None else float(f_hz)
    chain = planar_chain(model)
    q, frames, cubic = frame_angles(rec, model)
    floor = _rms_mm(polyline_distance(chain_polyline(chain, q), frames.x, frames.y))
    fits, resid = [], []
    for K in range(1, max_order + 1):
        B = fourier_basis(rec.t, f, K)
        c = np.linalg.lstsq(B, q, rcond=None)[0].T
        fits.append(c)
        resid.append(_rms_mm(polyline_distance(chain_polyline(chain, B @ c.T), frames.x, frames.y)))
    best = min(resid)
    K = next(k for k, r in enumerate(resid, start=1) if r <= (1 + tolerance) * best)
    lo, hi = np.array(chain.angle_min_rad), np.array(chain.angle_max_rad)
    qs = fourier_basis(rec.t, f, K) @ fits[K - 1].T
    if (qs < lo).any() or (qs > hi).any():
        j = int(np.argmax(((qs < lo) | (qs > hi)).any(axis=0)))
        raise MarkerError(
            f"{rec.file}: the measured motion leaves joint {j + 1}'s range",
            [
                BadValue(
                    f"joints[{j}]",
                    f"{math.degrees(np.abs(qs[:, j]).max()):.1f} deg",
                    f"within [{lo[j]:.3g}, {hi[j]:.3g}] rad",
                    rec.file,
                )
            ],
        )
    return MeasuredGait(rec.file, f, K, fits[K - 1], resid[K - 1], floor, _rms_mm(cubic), tuple(resid), rec.t, q)


def fourier_motion(n_joints: int, order: int) -> ca.Function:
    """ "joint_motion" ``(t, p) → (q, dq, ddq)`` (rad, rad/s, rad/s²) of an order-K series (module docstring)."""
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", 1 + n_joints * (2 * order + 1))
    w = 2 * ca.pi * p[0]
    c = ca.reshape(p[1:], n_joints, 2 * order + 1)
    q, dq, ddq = c[:, 0], ca.SX.zeros(n_joints), ca.SX.zeros(n_joints)
    for k in range(1, order + 1):
        a, b = c[:, 2 * k - 1], c[:, 2 * k]
        cs, sn = ca.cos(k * w * t), ca.sin(k * w * t)
        q += a * cs + b * sn
        dq += k * w * (b * cs - a * sn)
        ddq += -((k * w) ** 2) * (a * cs + b * sn)
    return ca.Function("joint_motion", [t, p], [q, dq, ddq], ["t", "p"], ["q", "dq", "ddq"])
