"""The body-wave families of SPEC §4 (paper eq 7–16), registered on import.

Sign convention (fixed once for symfish): x is measured from the nose (x = 0)
toward the tail (x = L); the default wave travels tailward, symfish phase
``φ = kx − 2πft``. The builders below are written as printed in the paper
(``φ_paper = kx + 2πft``, a wave travelling toward −x) and registered with
``convention="paper"``; the default ``direction="tailward"`` evaluates them at
``−t``. Pass ``direction="paper"`` to get the printed forms literally.

Envelope units: c1 (1), c2 (1/m), c3 (1/m²) so that c1 x + c2 x² + c3 x³ is in
metres; k (rad/m) ≥ 0, f (Hz) > 0.

Departures from the paper (each also in the family's ``doc``):

- ``oscillating-sine`` is a standing wave, registered with the ``"standing"``
  convention: both directions give ``(c1 x + c2 x²) sin(2πft)`` exactly.
- ``sinc`` (eq 12) reads "sinc" as ``sinc(φ) = sin φ/φ`` of the phase: bounded
  by the envelope, smooth, removable limit 1 at φ = 0 (a pulse travelling at
  c = 2πf/k, decaying away from it — not periodic). At the nose it equals the
  printed form. The printed form ``sin(φ)/(2πft)`` has a true pole at t = 0
  for x ≠ 0 and lives on as ``sinc-literal`` with ``1/d → d/(d² + ε²)``.
- ``dirichlet`` (eq 13–14) reads the periodic sinc as the Dirichlet kernel of
  the phase, ``sin(Nφ)/(N sin φ)``, N a positive integer, with its removable
  limits ±1 at φ = mπ (periodic in t, bounded by the envelope). The printed
  ``sin(Nφ)/(N sin 2πft)`` has true poles and lives on as ``dirichlet-literal``
  with ``1/d → d/(d² + ε²)``, d = N sin(2πft).
- ``dirichlet-damped`` (eq 15) has true poles at x = 0 and sin(2πft) = 0:
  ``1/(c1 x + c2 x²) → 1/sqrt(d² + eps_x²)`` and ``1/sin(2πft) → s/(s² + eps_t²)``;
  an amplitude scale ``a`` (m², default 1 = as printed) supplies the missing units.
- ``anguilliform`` (eq 16) multiplies the printed envelope by the travelling
  sine that the paper's text (not its equation) mentions.
- ``nurbs-*`` (eq 9) shape the envelope by a rational B-spline (see
  :mod:`symfish.waves.nurbs`) times ``sin φ``. Their default control values
  fit the same Videler-Hess envelope, which degree 2 and 3 both hold exactly:
  at their defaults ``nurbs-quadratic`` and ``nurbs-cubic`` are one wave.
- ``nurb-norm-*`` (eq 10-11) are the Lighthill envelopes over a constant norm;
  at an equal tail amplitude (the p2p study) they swim the Lighthill waves
  with the same coefficients, so their rows repeat those digit for digit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import casadi as ca

from symfish.infra.errors import BadValue
from symfish.waves.nurbs import register_nurbs_family
from symfish.waves.params import AMPLITUDE, FREQUENCY, WAVE_NUMBER
from symfish.waves.registry import ParamSpec, register_family
from symfish.waves.special import (
    dirichlet_kernel,
    regularised_inverse_magnitude,
    regularised_reciprocal,
    sinc,
)

__all__ = ["PUBLISHED_C12", "PUBLISHED_C3", "BUILTIN_FAMILIES"]

#: Published envelope coefficient sets (c1, c2) and c3 values (SPEC §4).
PUBLISHED_C12 = ((0.002, 0.00835), (0.2, 0.01736))
PUBLISHED_C3 = (0.01, 0.346)

C1 = ParamSpec("c1", "1", "linear envelope coefficient")
C2 = ParamSpec("c2", "1/m", "quadratic envelope coefficient")
C3 = ParamSpec("c3", "1/m^2", "cubic envelope coefficient")
K = ParamSpec("k", "rad/m", "wave number 2π/λ", lo=0.0, role=WAVE_NUMBER)
F = ParamSpec("f", "Hz", "tail-beat frequency", lo=0.0, lo_open=True, role=FREQUENCY)
N = ParamSpec("N", "1", "Dirichlet order", lo=1.0, hi=1000.0, integer=True)
ALPHA = ParamSpec("alpha", "1", "anguilliform growth rate")
EPS = ParamSpec("eps", "1", "regularisation width of the pole", lo=0.0, lo_open=True)
EPS_X = ParamSpec("eps_x", "m", "regularisation of 1/(c1 x + c2 x²)", lo=0.0, lo_open=True)
SCALE = ParamSpec("a", "m^2", "amplitude scale of eq 15 (1: as printed)", role=AMPLITUDE)
EPS_T = ParamSpec("eps_t", "1", "regularisation of 1/sin(2πft)", lo=0.0, lo_open=True)
C_POS = (ParamSpec("c1", "1", lo=0.0), ParamSpec("c2", "1/m", lo=0.0))

DEFAULTS: dict[str, float] = {
    "c1": PUBLISHED_C12[0][0],
    "c2": PUBLISHED_C12[0][1],
    "c3": PUBLISHED_C3[0],
    "f": 1.1,
    "N": 3.0,
    "alpha": 2.18,
    "a": 1.0,
    "eps": 0.05,
    "eps_x": 1e-4,
    "eps_t": 0.05,
}


def _quad(x: Any, p: Mapping[str, Any]) -> Any:
    return p["c1"] * x + p["c2"] * x**2


def _cubic(x: Any, p: Mapping[str, Any]) -> Any:
    return p["c1"] * x + p["c2"] * x**2 + p["c3"] * x**3


def _phase(x: Any, t: Any, p: Mapping[str, Any]) -> Any:
    return p["k"] * x + 2 * math.pi * p["f"] * t


def oscillating_sine(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """(c1 x + c2 x²) sin(2πft): standing, non-undulatory (same in both directions)."""
    return _quad(x, p) * ca.sin(2 * math.pi * p["f"] * t)


def lh_quadratic(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 7: (c1 x + c2 x²) sin(kx + 2πft)."""
    return _quad(x, p) * ca.sin(_phase(x, t, p))


def lh_cubic(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 8: (c1 x + c2 x² + c3 x³) sin(kx + 2πft)."""
    return _cubic(x, p) * ca.sin(_phase(x, t, p))


def nurb_norm_quadratic(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 10: (c1 x + c2 x²)/sqrt(c1² + c2²) · sin(kx + 2πft); needs c1² + c2² > 0.

    lh-quadratic over a constant: scaled to a tail amplitude (p2p, sweep
    --amplitude) it is lh-quadratic with the same c1, c2, to rounding.
    """
    return _quad(x, p) / ca.sqrt(p["c1"] ** 2 + p["c2"] ** 2) * ca.sin(_phase(x, t, p))


def nurb_norm_cubic(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 11: cubic envelope / sqrt(c1² + c2² + c3²) · sin(kx + 2πft).

    lh-cubic over a constant: scaled to a tail amplitude (p2p, sweep
    --amplitude) it is lh-cubic with the same c1, c2, c3, to rounding.
    """
    norm = ca.sqrt(p["c1"] ** 2 + p["c2"] ** 2 + p["c3"] ** 2)
    return _cubic(x, p) / norm * ca.sin(_phase(x, t, p))


def sinc_wave(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 12 read as (c1 x + c2 x²) · sinc(φ), sinc φ = sin φ/φ (limit 1 at φ = 0).

    Departs from the print (denominator 2πft instead of φ; equal at x = 0):
    bounded and smooth everywhere, no ε. The printed form is ``sinc-literal``.
    """
    return _quad(x, p) * sinc(_phase(x, t, p))


def sinc_literal(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 12 as printed, (c1 x + c2 x²) sin φ/(2πft), with 1/d → d/(d² + eps²).

    The pole at t = 0 (x ≠ 0) is not removable; the regularisation gives 0 at
    t = 0, at most 1/(2 eps) times the envelope, and departs from the print by
    the factor d²/(d² + eps²) (< 1 % once |2πft| > 10 eps). Decays like 1/t.
    """
    d = 2 * math.pi * p["f"] * t
    return _quad(x, p) * ca.sin(_phase(x, t, p)) * regularised_reciprocal(d, p["eps"])


def dirichlet(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 13–14 read as (c1 x + c2 x²) · sin(Nφ)/(N sin φ), limits ±1 at φ = mπ.

    Departs from the print (denominator N sin(2πft) instead of N sin φ; equal
    at x = 0): the Dirichlet kernel of the phase, periodic in t, |h| ≤
    envelope, removable limits only, no ε. N must be an integer (1 gives
    h = envelope). The printed form is ``dirichlet-literal``.
    """
    return _quad(x, p) * dirichlet_kernel(_phase(x, t, p), p["N"])


def dirichlet_literal(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 14 as printed, f(x) sin(Nφ)/(N sin 2πft), 1/d → d/(d² + eps²).

    f(x) = c1 x + c2 x² (eq 13). The poles at sin(2πft) = 0 are not removable
    (the numerator holds kx); the regularisation gives 0 there and departs
    from the print by d²/(d² + eps²), d = N sin(2πft).
    """
    d = p["N"] * ca.sin(2 * math.pi * p["f"] * t)
    return _quad(x, p) * ca.sin(p["N"] * _phase(x, t, p)) * regularised_reciprocal(d, p["eps"])


def dirichlet_damped(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 15: a/(c1 x + c2 x²) · sin φ/sin(2πft), both poles regularised.

    1/d → 1/sqrt(d² + eps_x²) for the envelope d = c1 x + c2 x² ≥ 0 (finite
    1/eps_x at the nose) and 1/s → s/(s² + eps_t²) for s = sin(2πft) (0 at
    the zeros of s). ``a`` (m², default 1: the printed form) fixes the units
    the print leaves out; with the published coefficients and a = 1 the
    amplitude is hundreds of metres, so scale ``a`` for a real fish.
    """
    env = p["a"] * regularised_inverse_magnitude(_quad(x, p), p["eps_x"])
    s = ca.sin(2 * math.pi * p["f"] * t)
    return env * ca.sin(_phase(x, t, p)) * regularised_reciprocal(s, p["eps_t"])


def anguilliform(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
    """eq 16 with its travelling sine: (c1 x + c2 x²) e^(α(x/L − 1)) sin(kx + 2πft)."""
    return _quad(x, p) * ca.exp(p["alpha"] * (x / L - 1)) * ca.sin(_phase(x, t, p))


def _nonzero_norm(*names: str) -> Any:
    def check(p: Mapping[str, float]) -> list[BadValue]:
        if sum(p[n] ** 2 for n in names) > 0:
            return []
        return [
            BadValue(
                ",".join(names), tuple(p[n] for n in names), "not all zero (the envelope is divided by their norm)"
            )
        ]

    return check


def _register_builtins() -> tuple[str, ...]:
    table = [
        ("oscillating-sine", oscillating_sine, (C1, C2, F), "standing", None),
        ("lh-quadratic", lh_quadratic, (C1, C2, K, F), "paper", None),
        ("lh-cubic", lh_cubic, (C1, C2, C3, K, F), "paper", None),
        ("nurbs-quadratic", 2, 4),
        ("nurbs-cubic", 3, 5),
        ("nurb-norm-quadratic", nurb_norm_quadratic, (C1, C2, K, F), "paper", _nonzero_norm("c1", "c2")),
        ("nurb-norm-cubic", nurb_norm_cubic, (C1, C2, C3, K, F), "paper", _nonzero_norm("c1", "c2", "c3")),
        ("sinc", sinc_wave, (C1, C2, K, F), "paper", None),
        ("sinc-literal", sinc_literal, (C1, C2, K, F, EPS), "paper", None),
        ("dirichlet", dirichlet, (C1, C2, K, F, N), "paper", None),
        ("dirichlet-literal", dirichlet_literal, (C1, C2, K, F, N, EPS), "paper", None),
        ("dirichlet-damped", dirichlet_damped, (*C_POS, K, F, SCALE, EPS_X, EPS_T), "paper", None),
        ("anguilliform", anguilliform, (C1, C2, K, F, ALPHA), "paper", None),
    ]
    for name, *row in table:
        if len(row) == 2:  # a NURBS envelope: degree, control points
            register_nurbs_family(name, degree=row[0], n_points=row[1], replace=True)
            continue
        builder, params, convention, check = row
        defaults = {s.name: DEFAULTS[s.name] for s in params if s.name in DEFAULTS}
        register_family(
            name,
            builder,
            params,
            defaults,
            convention=convention,
            doc=builder.__doc__ or "",
            check=check,
            replace=True,
            study=name not in PRINTED_WITH_POLES,
        )
    return tuple(row[0] for row in table)


#: The printed forms with true poles, registered with ``study=False``: kept out of the family
#: comparisons (the point-to-point study, :func:`symfish.swim.options.p2p_families`).
PRINTED_WITH_POLES = ("sinc-literal", "dirichlet-literal")


BUILTIN_FAMILIES: tuple[str, ...] = _register_builtins()
