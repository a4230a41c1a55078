"""Singular-safe special functions written in CasADi operations.

Each function accepts CasADi ``SX``/``MX`` expressions (or floats) and returns an
expression that is finite, with finite first and second derivatives, for every
finite input. They are the building blocks the singular body-wave families
(eq 12, 14, 15) use to keep NaN and inf out of the library:

- :func:`sinc` — ``sin(z)/z`` with its removable limit 1 at ``z = 0`` (Taylor
  branch for ``|z| < 0.1``; the other branch never sees ``z = 0``).
- :func:`dirichlet_kernel` — ``sin(N u)/(N sin u)`` for integer ``N``, with its
  removable limits ``±1`` at ``u = mπ``, evaluated as
  ``(-1)^(m(N-1)) · sinc(N δ)/sinc(δ)``, ``δ = u − mπ ∈ [−π/2, π/2]``.
- :func:`regularised_reciprocal` — ``d/(d² + ε²)``: an odd, smooth stand-in for
  ``1/d`` at a true (non-removable) pole; equal to ``1/d · (1 − ε²/d² + …)``
  for ``|d| ≫ ε`` and bounded by ``1/(2ε)``.
- :func:`regularised_inverse_magnitude` — ``1/sqrt(d² + ε²)``: a smooth stand-in
  for ``1/d`` when ``d ≥ 0`` (an envelope), bounded by ``1/ε``.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca

__all__ = [
    "SINC_TAYLOR_RADIUS",
    "sinc",
    "dirichlet_kernel",
    "regularised_reciprocal",
    "regularised_inverse_magnitude",
]

#: Below this ``|z|`` :func:`sinc` uses its Taylor series (error < 1e-22).
SINC_TAYLOR_RADIUS = 0.1


def sinc(z: Any) -> Any:
    """Unnormalised sinc ``sin(z)/z`` with ``sinc(0) = 1`` (z in radians)."""
    small = ca.fabs(z) < SINC_TAYLOR_RADIUS
    z_safe = ca.if_else(small, 1.0, z)  # the direct branch never divides by ~0
    z2 = z * z
    taylor = 1 - z2 / 6 * (1 - z2 / 20 * (1 - z2 / 42 * (1 - z2 / 72 * (1 - z2 / 110))))
    return ca.if_else(small, taylor, ca.sin(z_safe) / z_safe)


def _parity_sign(k: Any) -> Any:
    """``(-1)^k`` for an integer-valued expression ``k`` (exact, zero derivative)."""
    return 1 - 2 * ca.fabs(ca.fmod(k, 2))


def dirichlet_kernel(u: Any, n: Any) -> Any:
    """Dirichlet (periodic sinc) kernel ``sin(n u)/(n sin u)`` for integer ``n ≥ 1``.

    ``u`` in radians. At ``u = mπ`` it takes its limit ``(-1)^(m(n-1))``; the
    result lies in ``[-1, 1]``. For a non-integer ``n`` the poles at ``u = mπ``
    are not removable: callers validate ``n``.
    """
    m = ca.floor(u / math.pi + 0.5)
    delta = u - m * math.pi
    return _parity_sign(m * (n - 1)) * sinc(n * delta) / sinc(delta)


def regularised_reciprocal(d: Any, eps: Any) -> Any:
    """Smooth odd stand-in ``d/(d² + ε²)`` for ``1/d`` (``ε > 0``, units of d)."""
    return d / (d * d + eps * eps)


def regularised_inverse_magnitude(d: Any, eps: Any) -> Any:
    """Smooth stand-in ``1/sqrt(d² + ε²)`` for ``1/d`` with ``d ≥ 0`` (``ε > 0``)."""
    return 1 / ca.sqrt(d * d + eps * eps)
