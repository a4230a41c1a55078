"""The 3-D chord fit as a CasADi Function, its time derivatives in closed form.

The fit (see :mod:`symfish.gait.motion3d`): unit ends at the fixed stations
``x_e`` (cumulative lengths from the nose) on the midline, head-frame targets
``C_e = (ℓ_head − x_e, −h_y(x_e, t), h_z(x_e, t))``; from the unit's start
``C_s`` (the previous unit's target, the origin for the first) each joint of
the unit in turn points the rest of the unit at ``C_e`` within its bending
plane: ``θ0_i + q_i = β_i = atan2(−e_y, −e_x)``, ``e`` the vector (m) from the
joint to ``C_e`` in the joint's parent frame.

Instead of differentiating the whole graph (two forward ``jtimes``), every
quantity is carried with its first and second time derivatives (a *jet*
``(v, v̇, v̈)``), starting from the midline's ``h``, ``h_t`` and ``h_tt`` at
the stations (m, m/s, m/s²), through cheap steps that exploit the chain's
structure:

* aiming: ``β̇ = (e_x ė_y − e_y ė_x)/r²``, ``β̈ = (e_x ë_y − e_y ë_x −
  2β̇(e_x ė_x + e_y ė_y))/r²``, ``r² = e_x² + e_y²``; in the turned joint frame
  the target is at ``(−r, 0, e_z)``, so the next joint of the unit (a bracket
  ``(a, 0, d)`` further, then the constant ``Rx(α)``) sees
  ``(−r − a, sin α (e_z − d), cos α (e_z − d))`` — no matrix at all — and
  ``(cos β, sin β) = −(e_x, e_y)/r`` needs no trigonometric call;
* a later unit's vector ``C_e − C_s`` (head frame) is turned into its first
  joint's parent frame by the earlier joints in order: ``Rz(β)ᵀ`` on a jet is
  ``E = e^{−iβ}W``, ``Ė = e^{−iβ}Ẇ − iβ̇E``, ``Ë = e^{−iβ}Ẅ − iβ̇(e^{−iβ}Ẇ + Ė)
  − iβ̈E`` (``W = w_x + i w_y``), and ``Rx(α)ᵀ`` with ``α`` a multiple of π/2
  is a permutation with signs (its zero terms are never built).

The result equals the AD construction to rounding (tests/gait/test_chord3d.py)
at under half its operations: on ``paper_fish_3d``, after ``ca.cse``, 505 → 233
instructions for ``helical``, 353 → 129 for ``lh-quadratic`` (a planar family's
``e_y = 0`` at the pitch joints zeroes their frame terms).
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from symfish.gait.spatial import SpatialChain, rot_x
from symfish.infra.caches import Memo
from symfish.waves import family_key, get_family

__all__ = ["chord_spatial_motion"]

Jet = tuple[Any, Any, Any]  #: a value and its first and second time derivatives
Vec = tuple[Jet, Jet, Jet]  #: a 3-vector of jets (x, y, z)
_BUILT: Memo[ca.Function] = Memo("3-D chord fits", 32)


def _lin(a: float, x: Any, b: float, y: Any) -> Any:
    """``a x + b y`` for constants a, b, zero terms left out (SX sees no 0·x)."""
    terms = [c * v for c, v in ((a, x), (b, y)) if c != 0.0]
    return sum(terms[1:], terms[0]) if terms else 0.0


def _rx_t(alpha: float, w: Vec) -> Vec:
    """``Rx(α)ᵀ w`` for a constant ``α`` (rad)."""
    R = rot_x(alpha)  # exact 0 and ±1 at multiples of π/2
    c, s = float(R[1, 1]), float(R[2, 1])
    y = tuple(_lin(c, w[1][k], s, w[2][k]) for k in range(3))
    z = tuple(_lin(-s, w[1][k], c, w[2][k]) for k in range(3))
    return w[0], y, z  # type: ignore[return-value]


def _rz_t(beta: Jet, cos_sin: tuple[Any, Any], w: Vec) -> Vec:
    """``Rz(β)ᵀ w`` on jets: ``E = e^{−iβ}W``, ``Ė``, ``Ë`` as in the module doc."""
    c, s = cos_sin
    (x0, x1, x2), (y0, y1, y2), z = w

    def turn(a: Any, b: Any) -> tuple[Any, Any]:
        return c * a + s * b, c * b - s * a

    e0, f0 = turn(x0, y0)
    g1, h1 = turn(x1, y1)
    e1, f1 = g1 + beta[1] * f0, h1 - beta[1] * e0
    g2, h2 = turn(x2, y2)
    e2 = g2 + beta[1] * (h1 + f1) + beta[2] * f0
    f2 = h2 - beta[1] * (g1 + e1) - beta[2] * e0
    return (e0, e1, e2), (f0, f1, f2), z


def _aim(e: Vec, frame: bool, reach: bool) -> tuple[Jet, Any, Any]:
    """The aim ``β = atan2(−e_y, −e_x)`` (rad) as a jet; with ``frame`` also
    ``(cos β, sin β) = −(e_x, e_y)/r`` (``r = |(e_x, e_y)|``, m; no trigonometric
    call), with ``reach`` ``r`` as a jet (else None)."""
    (x, x1, x2), (y, y1, y2), _ = e
    r2 = x * x + y * y
    m = x * x1 + y * y1
    b1 = (x * y1 - y * x1) / r2
    b2 = (x * y2 - y * x2 - 2 * b1 * m) / r2
    beta = (ca.atan2(-y, -x), b1, b2)
    if not (frame or reach):
        return beta, None, None
    inv = 1 / ca.sqrt(r2)
    cos_sin = (-x * inv, -y * inv) if frame else None
    if not reach:
        return beta, cos_sin, None
    r1 = m * inv
    return beta, cos_sin, (r2 * inv, r1, (x1 * x1 + y1 * y1 + x * x2 + y * y2 - r1 * r1) * inv)


def _targets(chain: SpatialChain, family: str, L: float, direction: str, t: Any, p: Any) -> list[Vec]:
    """Head-frame unit-end targets ``C_e`` (m) as jets (``h_t``, ``h_tt`` by forward AD at
    the fixed station: fewer operations than the registry's Function of ``x`` and ``t``)."""
    fam = get_family(family)
    x_e, out = chain.head_length_m, []
    for unit in chain.units:
        x_e += sum(-chain.a_m[i] for i in unit)
        h = ca.vertcat(*fam.expr_yz(ca.SX(x_e), t, p, L, direction))
        h_t = ca.jtimes(h, t, ca.SX(1))
        h_tt = ca.jtimes(h_t, t, ca.SX(1))
        X = (chain.head_length_m - x_e, 0.0, 0.0)
        out.append((X, (-h[0], -h_t[0], -h_tt[0]), (h[1], h_t[1], h_tt[1])))
    return out


def _unit(chain: SpatialChain, unit: tuple[int, ...], e: Vec, frame: bool) -> list[tuple[Jet, Any]]:
    """Aim the joints of ``unit`` in turn at the target ``e`` (parent-frame jets of the
    first joint); per joint ``(β jet, (cos β, sin β) if frame else None)``."""
    out = []
    for j, i in enumerate(unit):
        last = j == len(unit) - 1
        beta, cos_sin, r = _aim(e, frame, not last)
        out.append((beta, cos_sin))
        if not last:
            a, d = chain.a_m[i], chain.d_m[i]
            e = _rx_t(chain.alpha_rad[i], ((-r[0] - a, -r[1], -r[2]), (0.0, 0.0, 0.0), (e[2][0] - d, e[2][1], e[2][2])))
    return out


def _chord(chain: SpatialChain, family: str, L: float, direction: str) -> ca.Function:
    n_p = len(get_family(family).param_names)
    t, p = ca.SX.sym("t"), ca.SX.sym("p", n_p)
    start: Vec = ((0.0,) * 3,) * 3  # type: ignore[assignment]  # joint 1, head on the axis
    done: list[tuple[int, Jet, Any]] = []
    targets = _targets(chain, family, L, direction, t, p)
    for k, (unit, C_e) in enumerate(zip(chain.units, targets, strict=True)):
        e = tuple(tuple(C_e[c][o] - start[c][o] for o in range(3)) for c in range(3))
        for i, beta, cs in done:  # into the unit's parent frame
            e = _rx_t(chain.alpha_rad[i], _rz_t(beta, cs, e))  # type: ignore[arg-type]
        aims = _unit(chain, unit, e, frame=k + 1 < len(chain.units))
        done += [(i, b, cs) for i, (b, cs) in zip(unit, aims, strict=True)]
        start = C_e
    q = ca.vertcat(*[b[0] - chain.theta_offset_rad[i] for i, b, _ in done])
    dq = ca.vertcat(*[b[1] for _, b, _ in done])
    ddq = ca.vertcat(*[b[2] for _, b, _ in done])
    return ca.Function("joint_motion", [t, p], ca.cse([q, dq, ddq]), ["t", "p"], ["q", "dq", "ddq"])


def chord_spatial_motion(chain: SpatialChain, family: str, L: float, direction: str = "tailward") -> ca.Function:
    """Named Function "joint_motion" ``(t, p) → (q, dq, ddq)`` (rad, rad/s, rad/s²) of the
    3-D chord fit, all joints in model order (see module doc)."""
    key = ("chord", chain, family_key(family), float(L), direction)
    return _BUILT.get(key, lambda: _chord(chain, family, float(L), direction))
