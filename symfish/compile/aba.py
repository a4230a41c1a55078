"""Articulated-body forward dynamics of a 6-DOF chain in the head's own frame, in CasADi SX.

The forward form of :func:`symfish.compile.rnea.rnea_body_chain` (Featherstone's
articulated-body algorithm, floating base): given the joint torques, the
external wrenches on the links (the water's) and generalised forces, it
returns the accelerations ``u̇`` that the head-frame equations
``D(q₀) u̇ + b(q_j, u, up, w) = (0, τ) + f_u`` give, in O(n) and without
forming ``D(q₀)``. The links' constant spatial inertias carry their entrained
water, so added mass is in the articulated inertias exactly as in ``D``.

A DH joint's motion transform factors as ``X = X_c X_z(θ)``: a constant ``X_c``
(``Rₓ(α)`` and the offset ``(a, 0, d)``, mostly zeros and ±1 at α a multiple of π/2) after
a turn about z by the joint angle. The backward pass works in each joint's own frame
(between the two factors), where the joint's motion subspace is ``e_z``: the child's
articulated inertia there is ``J = X_cᵀ I X_c`` (the constant product over its nonzeros),
``U = J e_z``, ``d = J₂₂``, and the projected inertia ``J − U Uᵀ/d`` has row and column 2
exactly zero (they are kept structurally zero, so its bias product and its turn skip them);
the velocity product ``c`` there is ``v_J × e_z q̇`` (4 nonzeros). It reaches the parent
as ``X_zᵀ (·) X_z``: rows and columns (0, 1) and (3, 4) turned, the symmetric 2×2 blocks
by the double angle. Forces and accelerations go through the same factors; each joint's
``1/d`` and the base's LDLᵀ solve (by rows, :func:`symfish.swim.ldl.spd_solve_rows`) take
one division per pivot; the head's articulated inertia has its own constant row and column 2
(joint 1 turns about its z), so that solve pivots on them first and its first column of L is
constant. On paper_fish_3d after ``casadi.cse``: 1 377 instructions (2 016
with dense transforms), 8 divisions; the same accelerations to rounding.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np

from symfish.compile.spatial_algebra import (
    DHRow,
    LinkBody,
    _body_force,
    _dh_joints,
    _sincos,
)
from symfish.infra.errors import DerivationError
from symfish.swim.ldl import exact_reciprocal, spd_solve_rows

__all__ = ["aba_body_chain", "articulated_body"]


def _symmetric(entry) -> ca.SX:  # noqa: ANN001 - (i, j) → SX
    """The symmetric 6×6 whose upper triangle is ``entry(i, j)`` (each entry built once)."""
    M = ca.SX(6, 6)
    for i in range(6):
        for j in range(i, 6):
            M[i, j] = M[j, i] = entry(i, j)
    return M


def _fixed_transform(a: float, d: float, alpha: float) -> np.ndarray:
    """The constant factor ``X_c`` of a DH joint's motion transform ``X = X_c X_z(θ)``:
    ``X_c = [[Rₓ(α)ᵀ, 0], [−Rₓ(α)ᵀ [p_c]×, Rₓ(α)ᵀ]]`` at ``p_c = (a, 0, d)``, ``X_z(θ) = diag(R_z(θ)ᵀ, R_z(θ)ᵀ)``
    (``R = R_z Rₓ``, ``p = R_z p_c``)."""
    sa, cal = _sincos(alpha)
    RxT = np.array([[1.0, 0.0, 0.0], [0.0, cal, -sa], [0.0, sa, cal]]).T
    pc = np.array([a, 0.0, d])
    skew = np.array([[0.0, -pc[2], pc[1]], [pc[2], 0.0, -pc[0]], [-pc[1], pc[0], 0.0]])
    return np.block([[RxT, np.zeros((3, 3))], [-RxT @ skew, RxT]])


def _congruence(M: ca.SX, X: np.ndarray) -> ca.SX:
    """``Xᵀ M X`` of a symmetric ``M`` and a constant ``X``, over ``X``'s nonzeros (each entry once)."""
    cols = [[(r, float(X[r, j])) for r in range(6) if X[r, j] != 0.0] for j in range(6)]

    def times(c: float, e: ca.SX) -> ca.SX:
        return e if c == 1.0 else -e if c == -1.0 else c * e

    def col(j: int) -> list:
        return [_sum([times(c, M[a, r]) for r, c in cols[j]]) for a in range(6)]

    B = [col(j) for j in range(6)]
    return _symmetric(lambda i, j: _sum([times(c, B[j][r]) for r, c in cols[i]]))


def _sum(terms: list) -> ca.SX:
    out = terms[0] if terms else ca.SX(0)
    for e in terms[1:]:
        out = out + e
    return out


def _turned(M: ca.SX, c: ca.SX, s: ca.SX) -> ca.SX:
    """``X_zᵀ M X_z`` of a symmetric ``M`` (:func:`_fixed_transform`): ``diag(R_z, R_z) M diag(R_z, R_z)ᵀ``,
    ``R_z = [[c, −s, 0], [s, c, 0], [0, 0, 1]]``: rows and columns (0, 1) and (3, 4) turned. A symmetric
    2×2 block ``[[m₀₀, m₀₁], [m₀₁, m₁₁]]`` turns as ``m₀₀ − e``, ``m₁₁ + e``, ``g cs + m₀₁ c₂`` with
    ``g = m₀₀ − m₁₁``, ``e = g s² + m₀₁ s₂`` (``c₂ = c² − s²``, ``s₂ = 2cs``); the pairs' cross block
    as its symmetric part turned so plus its antisymmetric part, which a plane turn keeps."""
    out = ca.SX(M)
    ss, cs = s * s, c * s
    c2, s2 = c * c - ss, 2 * cs
    for i in (0, 3):  # R M Rᵀ of [[m00, m01], [m01, m11]]
        m00, m01, m11 = M[i, i], M[i, i + 1], M[i + 1, i + 1]
        g = m00 - m11
        e = g * ss + m01 * s2
        out[i, i], out[i + 1, i + 1] = m00 - e, m11 + e
        out[i, i + 1] = out[i + 1, i] = g * cs + m01 * c2
    for i, j in ((0, 2), (0, 5), (3, 2), (3, 5)):  # R m of a column beside a pair
        a, b = c * M[i, j] - s * M[i + 1, j], s * M[i, j] + c * M[i + 1, j]
        out[i, j] = out[j, i] = a
        out[i + 1, j] = out[j, i + 1] = b
    a, b, k, d = M[0, 3], M[0, 4], M[1, 3], M[1, 4]  # R A Rᵀ of the pairs' cross block A = [[a, b], [k, d]]
    g, h, w = a - d, b + k, 0.5 * (b - k)  # A = [[a, h/2], [h/2, d]] + [[0, w], [−w, 0]]
    e, m = g * ss + h * cs, g * cs + 0.5 * (h * c2)
    out[0, 3] = out[3, 0] = a - e
    out[1, 4] = out[4, 1] = d + e
    out[0, 4] = out[4, 0] = m + w
    out[1, 3] = out[3, 1] = m - w
    return out


def _turned_force(f: ca.SX, c: ca.SX, s: ca.SX) -> ca.SX:
    """``X_zᵀ f = diag(R_z, R_z) f`` (:func:`_turned`)."""
    return ca.vertcat(c * f[0] - s * f[1], s * f[0] + c * f[1], f[2], c * f[3] - s * f[4], s * f[3] + c * f[4], f[5])


def _turned_motion(m: ca.SX, c: ca.SX, s: ca.SX) -> ca.SX:
    """``X_z m = diag(R_zᵀ, R_zᵀ) m``."""
    return ca.vertcat(c * m[0] + s * m[1], c * m[1] - s * m[0], m[2], c * m[3] + s * m[4], c * m[4] - s * m[3], m[5])


def _twist(x: ca.SX) -> ca.SX:
    """Level-fish speeds (v, ω_z, ω_y, ω_x) → spatial (ω, v), as :func:`rnea_body_chain` orders them."""
    return ca.vertcat(x[5], x[4], x[3], x[0], x[1], x[2])


def aba_body_chain(dh: Sequence[DHRow], bodies: Sequence[LinkBody], name: str = "forward_dynamics_body") -> ca.Function:
    """``name(qj, u, tau, up, w, f_u) → du``: the head-frame chain's accelerations (SI).

    ``qj`` joint angles (rad), ``u`` the level fish's generalised speeds (m/s,
    rad/s; :func:`symfish.compile.rnea.rnea_body_chain`), ``tau`` joint torques
    (N·m), ``up`` world up in the head frame, ``w`` (6×(n+1)) external wrenches
    (n, f) on each link at its frame origin in its frame, ``f_u`` generalised
    forces in ``u``'s order (N, N·m). ``du`` solves
    ``inverse_dynamics_body(qj, u, du, up, w) = (0, tau) + f_u``.
    """
    nj = len(dh)
    qj, u, tau, up = ca.SX.sym("qj", nj), ca.SX.sym("u", 6 + nj), ca.SX.sym("tau", nj), ca.SX.sym("up", 3)
    w, fu = ca.SX.sym("w", 6, nj + 1), ca.SX.sym("f_u", 6 + nj)
    du = articulated_body(dh, bodies, qj, u, tau, up, lambda _twists: w, fu)
    return ca.Function(name, [qj, u, tau, up, w, fu], [du], ["qj", "u", "tau", "up", "w", "f_u"], ["du"])


def articulated_body(
    dh: Sequence[DHRow],
    bodies: Sequence[LinkBody],
    qj: ca.SX,
    u: ca.SX,
    tau: ca.SX,
    up: ca.SX,
    wrenches: Callable[[ca.SX], ca.SX],
    fu: ca.SX,
) -> ca.SX:
    """:func:`aba_body_chain`'s ``du`` as an SX expression, the external wrenches a function of the
    links' twists: ``wrenches(twists) → w``, ``twists`` (6×(n+1), head first) each link's ``(ω, v)``
    in its frame (rad/s, m/s; :func:`symfish.water.hydro.build_link_water`'s input), which the
    forward pass computes once for the water and for the bodies' own forces."""
    if len(bodies) != len(dh) + 1:
        raise DerivationError(f"ABA chain: {len(bodies)} bodies for {len(dh)} joints (need joints + 1)")
    nj = len(dh)
    carried = [
        (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N) for b in bodies
    ]
    joints = _dh_joints(dh, qj)
    fixed = [_fixed_transform(a, d_, alpha) for _theta0, d_, a, alpha in dh]
    Xc = [ca.DM(ca.sparsify(ca.DM(X))) for X in fixed]
    turns = [(R[0, 0], R[1, 0]) for R, _p, _S in joints]  # R_z(θ)'s (cos θ, sin θ): R = R_z Rₓ(α)
    v, vj, ups = [_twist(u)], [], [up]
    for k, (R, _p, _S) in enumerate(joints):
        vj.append(_turned_motion(v[-1], *turns[k]))  # the child's twist in joint k's frame
        vj[-1][2] = vj[-1][2] + u[6 + k]
        v.append(Xc[k] @ vj[-1])
        ups.append(R.T @ ups[-1])
    w = wrenches(ca.horzcat(*v))
    ps = [_body_force(carried[i], v[i], ca.SX.zeros(6), ups[i]) - w[:, i] for i in range(nj + 1)]
    ps[0] = ps[0] - _twist(fu[:6])
    IA = [ca.SX(ca.DM(c[0])) for c in carried]
    U, rd, uu, cj = [None] * nj, [None] * nj, [None] * nj, [None] * nj
    for k in range(nj - 1, -1, -1):  # in joint k's own frame (X_c's parent side), where S = e_z
        J, pj = _congruence(IA[k + 1], fixed[k]), Xc[k].T @ ps[k + 1]
        U[k] = J[:, 2]
        uu[k] = tau[k] + fu[6 + k] - pj[2]
        rd[k] = exact_reciprocal(J[2, 2])
        Ud = U[k] * rd[k]
        Ia = _symmetric(lambda i, j: ca.SX(0) if 2 in (i, j) else J[i, j] - U[k][i] * Ud[j])  # noqa: B023
        x, qd = vj[k], u[6 + k]  # c = vj ×m (e_z q̇)
        cj[k] = ca.vertcat(x[1] * qd, -(x[0] * qd), 0, x[4] * qd, -(x[3] * qd), 0)
        pa = pj + Ia @ cj[k] + Ud * uu[k]
        pa[2] = tau[k] + fu[6 + k]  # e_zᵀ pa: the joint's own torque (Ia e_z = 0)
        IA[k] = IA[k] + _turned(Ia, *turns[k])
        ps[k] = ps[k] + _turned_force(pa, *turns[k])
    order = [2, 0, 1, 3, 4, 5]  # the head's row and column 2 are its own constants (Ia e_z = 0): pivot them first
    x = spd_solve_rows(IA[0][order, order], -ps[0][order])
    a0 = a = ca.vertcat(*[x[order.index(i)] for i in range(6)])
    ddq = []
    for k in range(nj):
        aj = _turned_motion(a, *turns[k]) + cj[k]
        ddq.append((uu[k] - ca.dot(U[k], aj)) * rd[k])
        aj[2] = aj[2] + ddq[-1]
        a = Xc[k] @ aj
    return ca.vertcat(a0[3], a0[4], a0[5], a0[2], a0[1], a0[0], *ddq)
