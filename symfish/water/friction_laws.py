"""Mean skin-friction coefficients ``C_F(Re)`` of a smooth plate (or body) of length ``x`` from its leading edge.

Each law gives the *mean* coefficient over ``[0, x]`` at ``Re = U x / ν``, so the
friction on the span ``[x_a, x_b]`` of a body is ``½ ρ U² P (x_b C_F(Re_b) −
x_a C_F(Re_a))`` (P the wetted perimeter): :mod:`symfish.water.skin_friction`
uses that difference per link. The functions work on floats and on CasADi
expressions alike (CasADi's ``log`` and ``sqrt`` take both):

* :func:`blasius_mean` — laminar flat plate, ``C_F = 1.328/√Re`` (Blasius 1908;
  Schlichting & Gersten, *Boundary-Layer Theory*, 9th ed., eq. 6.59);
* :func:`ittc57` — the ITTC-1957 model–ship correlation line,
  ``C_F = 0.075/(log₁₀ Re − 2)²`` (ITTC 1957; it contains a form allowance of
  about 12 % over the turbulent flat plate, and is the friction line of the
  ITTC-1978 performance prediction method): ``Re = 1e6`` → 0.004688;
* :func:`prandtl_schlichting` — the turbulent plate with a laminar leading
  part (transition at ``Re_crit = 5·10⁵``): ``C_F = 0.455/(log₁₀ Re)^2.58 −
  1700/Re`` (Prandtl–Schlichting, Schlichting & Gersten eq. 21.16 with
  Table 21.1's A = 1700); :func:`transition` joins it to Blasius where the
  boundary layer is laminar (a smooth maximum of the two);
* :func:`hoerner_form_factor` — ``1 + k = 1 + 1.5 (d/L)^{3/2} + 7 (d/L)³`` of a
  streamlined body of revolution of diameter d and length L (Hoerner 1965,
  *Fluid-Dynamic Drag*, ch. 6, eq. 27): the pressure drag of the body's
  thickness as a factor on its friction (ITTC-1978: ``C_V = (1 + k) C_F``).

``Re`` below :data:`RE_FLOOR` is read as ``√(Re² + RE_FLOOR²)``: the turbulent
lines are singular at ``Re = 100`` (ITTC) and ``Re = 1`` (Prandtl–Schlichting),
and a swim starting at rest passes there; at ``Re ≥ 10⁵`` the floor moves ``Re``
by less than 5e-5 and ``C_F`` by less than 2e-5 relative (at ``10⁶``: 5e-7, 2e-7).
"""

from __future__ import annotations

import math

import casadi as ca

__all__ = [
    "RE_FLOOR",
    "TRANSITION_SHARPNESS",
    "blasius_mean",
    "ittc57",
    "prandtl_schlichting",
    "transition",
    "hoerner_form_factor",
    "MEAN_LAWS",
]

RE_FLOOR = 1.0e3
#: δ of the smooth maximum ``½(a + b + √((a − b)² + δ²))`` joining Blasius and Prandtl–Schlichting (1e-5
#: in C_F: at most 5e-6 above the larger of the two, where they cross)
TRANSITION_SHARPNESS = 1.0e-5
_LN10 = math.log(10.0)


def _log10(x):
    return ca.log(x) / _LN10


def _sqrt(x):
    return ca.sqrt(x)


def _floored(re):
    return _sqrt(re * re + RE_FLOOR * RE_FLOOR)


def blasius_mean(re):
    """Laminar flat plate's mean ``C_F = 1.328/√Re`` (twice Blasius' local 0.664/√Re_x)."""
    return 1.328 / _sqrt(_floored(re))


def ittc57(re):
    """ITTC-1957 correlation line ``C_F = 0.075/(log₁₀ Re − 2)²``."""
    lg = _log10(_floored(re)) - 2.0
    return 0.075 / (lg * lg)


def prandtl_schlichting(re):
    """Turbulent plate with laminar leading part, ``0.455/(log₁₀ Re)^2.58 − 1700/Re`` (negative at low Re)."""
    r = _floored(re)
    lg = _log10(r)
    return 0.455 / lg**2.58 - 1700.0 / r


def transition(re):
    """The larger of :func:`blasius_mean` and :func:`prandtl_schlichting`, joined smoothly."""
    a, b = blasius_mean(re), prandtl_schlichting(re)
    return 0.5 * (a + b + _sqrt((a - b) * (a - b) + TRANSITION_SHARPNESS**2))


def hoerner_form_factor(diameter_m: float, length_m: float) -> float:
    """``1 + k = 1 + 1.5 (d/L)^1.5 + 7 (d/L)³`` (Hoerner 1965, ch. 6)."""
    r = diameter_m / length_m
    return 1.0 + 1.5 * r**1.5 + 7.0 * r**3


#: friction-law name → its mean C_F(Re) (the laws :mod:`symfish.water.skin_friction` evaluates by difference)
MEAN_LAWS = {"ittc57": ittc57, "transition": transition}
