"""Lighthill elongated-body quantities (SPEC §3, paper eq 4–6).

Source: M. J. Lighthill, "Note on the swimming of slender fish", J. Fluid
Mech. 9 (1960) 305–317 (small-amplitude elongated-body theory, trailing-edge
terms). With h(x, t) the midline (m), U the forward speed (m/s), all evaluated
at the tail x = L and averaged over one period (``mean``):

- V = ∂h/∂t + U ∂h/∂x (m/s), eq 4; W = ∂h/∂t (m/s).
- m(L) = Cm · ¼ π ρ s(L)² (kg/m): lateral added mass per unit length at the
  tail, s(L) the span there, Cm an added-mass coefficient (1 = Lighthill's).
- P = m U mean(W V) (W): mean rate of working of the fish on the water.
- E = ½ m U mean(V²) (W): kinetic energy shed into the wake per unit time.
- T = ½ m mean(W² − U² (∂h/∂x)²) (N): mean reactive thrust; T U = P − E.
- ηf = T U / P = 1 − ½ mean(V²)/mean(W V), eq 5.

Means use n uniform samples over [t0, t0 + 1/f): exact for trigonometric
polynomials of degree < n/2 in t, so exact for sinusoidal waves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.params import FREQUENCY
from symfish.waves.registry import Family
from symfish.waves.wave import Wave

__all__ = [
    "LighthillResult",
    "added_mass_per_length",
    "lateral_velocity",
    "lighthill",
    "build_lighthill_function",
]


@dataclass(frozen=True)
class LighthillResult:
    """Mean Lighthill quantities at the tail over one period.

    U (m/s) forward speed; added_mass m(L) (kg/m); mean_WV = mean(W V) and
    mean_V2 = mean(V²) (m²/s²); froude_efficiency ηf (1); thrust T (N);
    power P (W) the fish puts into the water; wake_power E (W) shed into the
    wake. T·U = P − E.
    """

    U: float
    added_mass: float
    mean_WV: float
    mean_V2: float
    froude_efficiency: float
    thrust: float
    power: float
    wake_power: float


def added_mass_per_length(span: float, rho: float = 1000.0, Cm: float = 1.0) -> float:
    """m = Cm · ¼ π ρ s² (kg/m) for span s (m), density ρ (kg/m³), coefficient Cm."""
    probs = [
        BadValue(n, v, "finite number > 0")
        for n, v in (("span", span), ("rho", rho), ("Cm", Cm))
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0)
    ]
    if probs:
        raise WaveError("invalid added-mass inputs", probs)
    return Cm * 0.25 * math.pi * rho * span**2


def lateral_velocity(wave: Wave, x: Any, t: Any, U: float) -> np.ndarray:
    """V(x, t) = ∂h/∂t + U ∂h/∂x (m/s), eq 4; x (m), t (s), U (m/s) broadcast."""
    d = wave.derivatives(x, t)
    return d.h_t + U * d.h_x


def _planar_only(family: Family) -> None:
    if family.is_3d:
        raise WaveError(
            f"Lighthill's elongated-body quantities here are planar: wave family "
            f"{family.name!r} has a vertical component",
            [BadValue("family", family.name, "a planar family (h_z = 0)")],
        )


def _means(W: Any, hx: Any, U: Any, mean: Any) -> tuple[Any, Any, Any]:
    V = W + U * hx
    return mean(W * V), mean(V * V), mean(W * W - U * U * hx * hx)


def lighthill(
    wave: Wave,
    U: float,
    span: float,
    rho: float = 1000.0,
    Cm: float = 1.0,
    *,
    n: int = 256,
    t0: float = 0.0,
    period: float | None = None,
) -> LighthillResult:
    """Lighthill efficiency, thrust and power of ``wave`` swimming at U (m/s).

    span: s(L) at the tail (m); rho (kg/m³); Cm added-mass coefficient; n
    samples per period starting at t0 (s); period (s) defaults to 1/f.
    Raises WaveError when mean(W V) = 0 (no work done: ηf undefined).
    """
    _planar_only(wave.spec)
    m = added_mass_per_length(span, rho, Cm)
    if not (isinstance(U, (int, float)) and math.isfinite(U)):
        raise WaveError("invalid forward speed", [BadValue("U", U, "finite number (m/s)")])
    if not (isinstance(n, int) and n >= 4):
        raise WaveError("invalid sample count", [BadValue("n", n, "integer >= 4")])
    T = wave.period if period is None else float(period)
    if not (math.isfinite(T) and T > 0):
        raise WaveError("invalid period", [BadValue("period", period, "finite number > 0 (s)")])
    t = t0 + T * np.arange(n) / n
    d = wave.derivatives(wave.L, t)
    mean_wv, mean_v2, mean_thr = (float(v) for v in _means(d.h_t, d.h_x, U, np.mean))
    scale = float(np.mean(d.h_t**2)) + U * U * float(np.mean(d.h_x**2))
    if not abs(mean_wv) > 1e-14 * scale:
        raise WaveError(
            f"wave {wave.family!r}: Froude efficiency undefined at U = {U} m/s",
            [BadValue("mean(W V)", mean_wv, "non-zero (the tail does work)")],
        )
    return LighthillResult(
        U=float(U),
        added_mass=m,
        mean_WV=mean_wv,
        mean_V2=mean_v2,
        froude_efficiency=1.0 - 0.5 * mean_v2 / mean_wv,
        thrust=0.5 * m * mean_thr,
        power=m * U * mean_wv,
        wake_power=0.5 * m * U * mean_v2,
    )


def build_lighthill_function(family: Family, n: int = 64, direction: str = "tailward") -> ca.Function:
    """CasADi Function ``(p, L, U, m) -> (eta, thrust, power, mean_WV, mean_V2)``.

    Symbolic counterpart of :func:`lighthill` for the optimiser: p the
    parameter vector (family order), L (m), U (m/s), m added mass (kg/m); n
    uniform samples over one period 1/f starting at t = 0. Same formulas, same
    compiled wave. ηf divides by mean(W V): keep it away from 0 in a problem.
    """
    _planar_only(family)
    i_f = family.role_index(FREQUENCY)
    if i_f is None:
        raise WaveError(f"wave family {family.name!r} has no frequency parameter (role 'frequency') to set a period")
    F = family.function(direction)
    Fm = F.map(f"{F.name()}_period", "serial", n, [2, 3], [])
    p = ca.MX.sym("p", len(family.params))
    L, U, m = ca.MX.sym("L"), ca.MX.sym("U"), ca.MX.sym("m")
    freq = p[i_f]
    t = ca.DM(np.arange(n)).T / (n * freq)
    outs = Fm(L * ca.DM.ones(1, n), t, p, L)
    mean_wv, mean_v2, mean_thr = _means(outs[1], outs[2], U, lambda a: ca.sum2(a) / n)
    eta = 1 - 0.5 * mean_v2 / mean_wv
    return ca.Function(
        f"lighthill_{F.name()}",
        [p, L, U, m],
        [eta, 0.5 * m * mean_thr, m * U * mean_wv, mean_wv, mean_v2],
        ["p", "L", "U", "m"],
        ["eta", "thrust", "power", "mean_WV", "mean_V2"],
    )
