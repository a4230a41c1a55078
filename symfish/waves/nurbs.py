"""Rational B-spline (NURBS) envelopes for the eq 9 body-wave families.

The envelope is a NURBS *function* of u = x/L ∈ [0, 1]:

    A(u) = Σ wi Pi Ni,p(u) / Σ wi Ni,p(u)

with control values Pi (m), weights wi (> 0, dimensionless), degree p and a
clamped uniform knot vector. The B-spline basis comes from SciPy
(``scipy.interpolate.BSpline`` → ``PPoly.from_spline``): each Ni,p is
converted once, at build time, into its polynomial pieces per knot span; the
pieces are then written in CasADi operations so that the same envelope works
with numbers, SX and MX and is differentiable (numerator and denominator are
the homogeneous-coordinate splines). ``casadi.bspline`` would be the other
library route but is MX-only. Outside [0, 1] u is clamped to the nearest end
(derivatives at x = 0 and x = L are the one-sided ones from inside the body).

The wave is ``h = A(x/L) · sin(kx + 2πft)`` (paper convention; symfish's
default evaluates it tailward, see :mod:`symfish.waves.builtin`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
from scipy.interpolate import BSpline, PPoly, make_lsq_spline

from symfish.infra.caches import register_clear
from symfish.infra.errors import BadValue, WaveError
from symfish.waves.params import FREQUENCY, WAVE_NUMBER
from symfish.waves.registry import Family, ParamSpec, register_family

__all__ = [
    "clamped_uniform_knots",
    "nurbs_envelope",
    "nurbs_envelope_yz",
    "register_nurbs_family",
    "register_nurbs3d_family",
]


def clamped_uniform_knots(n_points: int, degree: int) -> np.ndarray:
    """Clamped (open) uniform knot vector on [0, 1] for n_points control values."""
    if degree < 1 or n_points < degree + 1:
        raise WaveError(
            "a NURBS needs degree >= 1 and at least degree + 1 control points",
            [BadValue("n_points", n_points, f">= degree + 1 = {degree + 1}")],
        )
    inner = np.linspace(0.0, 1.0, n_points - degree + 1)[1:-1]
    return np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])


@lru_cache(maxsize=64)
def _pieces(knots: tuple[float, ...], degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Span starts (n_spans,) and power-basis coefficients (n_basis, n_spans, degree+1)."""
    t = np.asarray(knots)
    n = len(t) - degree - 1
    starts = None
    coeffs = []
    for i in range(n):
        pp = PPoly.from_spline(BSpline(t, np.eye(n)[i], degree, extrapolate=False))
        keep = np.nonzero(np.diff(pp.x) > 0)[0]
        starts = pp.x[keep]
        coeffs.append(pp.c[:, keep].T)  # highest power first
    return np.asarray(starts), np.asarray(coeffs)


register_clear("NURBS basis pieces", _pieces.cache_clear)


def _poly(c: Sequence[Any], s: Any) -> Any:
    out = c[0]
    for ci in c[1:]:
        out = out * s + ci
    return out


def _spline(u: Any, coef: Sequence[Any], starts: np.ndarray, pieces: np.ndarray) -> Any:
    """Σ coef_i N_i(u) for u in [0, 1], span selected by if_else."""
    n_basis, n_spans, order = pieces.shape
    span_polys = []
    for j in range(n_spans):
        c = [
            sum((coef[i] * float(pieces[i, j, m]) for i in range(n_basis) if pieces[i, j, m] != 0.0), start=0.0)
            for m in range(order)
        ]
        span_polys.append(_poly(c, u - float(starts[j])))
    out = span_polys[-1]
    for j in range(n_spans - 2, -1, -1):
        out = ca.if_else(u < float(starts[j + 1]), span_polys[j], out)
    return out


def nurbs_envelope(u: Any, P: Sequence[Any], w: Sequence[Any], degree: int) -> Any:
    """A(u) = Σ wi Pi Ni,p(u) / Σ wi Ni,p(u), clamped uniform knots, u clamped to [0, 1].

    P (m) and w (> 0) may be numbers or CasADi symbols; the result has the
    type of the inputs (SX/MX).
    """
    if len(P) != len(w):
        raise WaveError(
            "NURBS control values and weights differ in number",
            [BadValue("w", len(w), f"{len(P)} weights, one per control value")],
        )
    knots = clamped_uniform_knots(len(P), degree)
    starts, pieces = _pieces(tuple(knots), degree)
    # if_else, not fmin/fmax: at u = 0 and u = 1 exactly, AD must give the inside
    # derivative (fmin/fmax split a tie's derivative in half).
    uc = ca.if_else(u > 1.0, 1.0, ca.if_else(u < 0.0, 0.0, u))
    num = _spline(uc, [wi * pi for wi, pi in zip(w, P, strict=True)], starts, pieces)
    den = _spline(uc, list(w), starts, pieces)
    return num / den


def nurbs_envelope_yz(u: Any, P: Sequence[Any], Z: Sequence[Any], w: Sequence[Any], degree: int) -> tuple[Any, Any]:
    """The two components of a NURBS with control points ``(Pi, Zi)`` (m) and weights wi.

    Shared weights: ``A_y = Σ wi Pi Ni / Σ wi Ni`` and ``A_z = Σ wi Zi Ni / Σ wi Ni``
    (homogeneous coordinates of a curve in the plane of (y, z) values); with
    all ``Zi = 0``, ``A_y`` is :func:`nurbs_envelope` and ``A_z = 0``.
    """
    if not len(P) == len(Z) == len(w):
        raise WaveError(
            "NURBS control points and weights differ in number",
            [BadValue("Z, w", (len(Z), len(w)), f"{len(P)} each, one per point")],
        )
    knots = clamped_uniform_knots(len(P), degree)
    starts, pieces = _pieces(tuple(knots), degree)
    uc = ca.if_else(u > 1.0, 1.0, ca.if_else(u < 0.0, 0.0, u))
    den = _spline(uc, list(w), starts, pieces)
    num_y = _spline(uc, [wi * pi for wi, pi in zip(w, P, strict=True)], starts, pieces)
    num_z = _spline(uc, [wi * zi for wi, zi in zip(w, Z, strict=True)], starts, pieces)
    return num_y / den, num_z / den


def _videler_hess_defaults(n_points: int, degree: int, L: float = 0.45) -> dict[str, float]:
    """Control values (weights 1) of the Videler–Hess envelope a/L = 0.02 − 0.08u + 0.16u².

    Least-squares fit (SciPy ``make_lsq_spline``) on the family's knots; for
    degree ≥ 2 the spline space contains the quadratic, so the fit is exact.
    L = 0.45 m (the bundled paper fish).
    """
    knots = clamped_uniform_knots(n_points, degree)
    u = np.linspace(0.0, 1.0, 8 * n_points)
    amp = make_lsq_spline(u, L * (0.02 - 0.08 * u + 0.16 * u**2), knots, k=degree).c
    out = {f"P{i}": round(float(a), 9) for i, a in enumerate(amp)}
    out.update({f"w{i}": 1.0 for i in range(n_points)})
    return out


def register_nurbs_family(
    name: str, degree: int, n_points: int, defaults: Mapping[str, float] | None = None, replace: bool = False
) -> Family:
    """Register ``name``: h = A(x/L) sin(kx + 2πft), A a degree-p NURBS of n_points.

    Parameters ``P0..P{n-1}`` (m), ``w0..w{n-1}`` (> 0), ``k`` (rad/m), ``f``
    (Hz). Default control values reproduce the Videler–Hess envelope of a
    0.45 m fish (weights 1, degree >= 2), f = 1.1 Hz; k has no default. Being
    exact, they give the same envelope for every degree >= 2 and point count:
    nurbs-quadratic and nurbs-cubic at their defaults are one wave.
    """
    clamped_uniform_knots(n_points, degree)  # validates degree / count

    def builder(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
        P = [p[f"P{i}"] for i in range(n_points)]
        w = [p[f"w{i}"] for i in range(n_points)]
        env = nurbs_envelope(x / L, P, w, degree)
        return env * ca.sin(p["k"] * x + 2 * math.pi * p["f"] * t)

    specs = [ParamSpec(f"P{i}", "m", "NURBS control value") for i in range(n_points)]
    specs += [ParamSpec(f"w{i}", "1", "NURBS weight", lo=0.0, lo_open=True) for i in range(n_points)]
    specs += [
        ParamSpec("k", "rad/m", "wave number", lo=0.0, role=WAVE_NUMBER),
        ParamSpec("f", "Hz", "tail-beat frequency", lo=0.0, lo_open=True, role=FREQUENCY),
    ]
    full_defaults = {**_videler_hess_defaults(n_points, degree), "f": 1.1, **(defaults or {})}
    doc = (
        f"eq 9: degree-{degree} NURBS envelope of {n_points} control values "
        f"(clamped uniform knots, u = x/L) times sin(kx + 2πft). The default control "
        f"values fit the Videler–Hess envelope exactly (the same curve at every degree >= 2)."
    )
    return register_family(name, builder, specs, full_defaults, convention="paper", doc=doc, replace=replace)


def register_nurbs3d_family(
    name: str, degree: int, n_points: int, defaults: Mapping[str, float] | None = None, replace: bool = False
) -> Family:
    """Register the 3-D ``name``: ``h_y = A_y(x/L) sin φ``, ``h_z = A_z(x/L) sin(φ + phase_z)``.

    ``(A_y, A_z)`` is a degree-p NURBS of n_points two-component control
    points ``(P_i, Z_i)`` (m) with shared weights ``w_i`` (> 0), see
    :func:`nurbs_envelope_yz`; φ = kx + 2πft (paper convention) and
    ``phase_z`` (rad) the vertical component's phase lead. With every
    ``Z_i = 0`` the wave is the planar :func:`register_nurbs_family` wave of
    the same P, w, k, f. Defaults: P the Videler–Hess envelope, Z half of it,
    ``phase_z = π/2`` (an elliptic helix whose vertical axis is half the
    lateral one), f = 1.1 Hz; k has no default.
    """
    clamped_uniform_knots(n_points, degree)

    def builder(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> tuple[Any, Any]:
        P = [p[f"P{i}"] for i in range(n_points)]
        Z = [p[f"Z{i}"] for i in range(n_points)]
        w = [p[f"w{i}"] for i in range(n_points)]
        a_y, a_z = nurbs_envelope_yz(x / L, P, Z, w, degree)
        phi = p["k"] * x + 2 * math.pi * p["f"] * t
        return a_y * ca.sin(phi), a_z * ca.sin(phi + p["phase_z"])

    specs = [ParamSpec(f"P{i}", "m", "NURBS control point, lateral") for i in range(n_points)]
    specs += [ParamSpec(f"Z{i}", "m", "NURBS control point, vertical") for i in range(n_points)]
    specs += [ParamSpec(f"w{i}", "1", "NURBS weight", lo=0.0, lo_open=True) for i in range(n_points)]
    specs += [
        ParamSpec("k", "rad/m", "wave number", lo=0.0, role=WAVE_NUMBER),
        ParamSpec("f", "Hz", "tail-beat frequency", lo=0.0, lo_open=True, role=FREQUENCY),
        ParamSpec("phase_z", "rad", "phase lead of the vertical component"),
    ]
    base = _videler_hess_defaults(n_points, degree)
    vertical = {f"Z{i}": round(0.5 * base[f"P{i}"], 9) for i in range(n_points)}
    full_defaults = {**base, **vertical, "f": 1.1, "phase_z": round(math.pi / 2, 15), **(defaults or {})}
    doc = (
        f"eq 9 in 3-D: degree-{degree} NURBS of {n_points} control points (P_i, Z_i) with "
        f"shared weights (clamped uniform knots, u = x/L): h_y = A_y sin(kx + 2πft), "
        f"h_z = A_z sin(kx + 2πft + phase_z)."
    )
    return register_family(
        name, builder, specs, full_defaults, convention="paper", doc=doc, replace=replace, components=2
    )
