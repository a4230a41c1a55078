"""The 6-DOF base's equations of motion, its loads in the head's own frame.

:mod:`symfish.swim.base6`: with ``u = G q̇`` the equations are
``D(q₀) u̇ + b(q_j, u, Rᵀe_z) = Q(q₀, u) + (0, τ)``, ``b`` the head-frame
recursive Newton–Euler bias (``inverse_dynamics_body``: gravity and buoyancy
along the head frame's up), and ``q̈ = G⁻¹ (u̇ − Ġ q̇)``. The model's own
water (``water.links``) enters that pass as each link's wrench in its frame,
from the twists of the same pass (:func:`symfish.water.hydro.build_link_water`);
a caller's ``hydro`` Function enters as ``Q(q₀, u)``. ``D(q₀)`` and the
RNEA's joint transforms depend on the joint angles alone. Servo-driven joints
take ``u̇`` from the articulated-body algorithm (``forward_dynamics_body``,
O(n), no ``D(q₀)``; with runtime coefficients, which blend D, ``D(q₀)`` is
factorised). Prescribed joints need only the base block of ``D(q₀)``:
``D_bj q̈_j + b`` is one head-frame pass at ``u̇ = (0, q̈_j)``; that block's
LDLᵀ factors and ``D_jb`` are terms of the joint angles alone
(:meth:`LevelFrameEquations.joint_terms_of`), which a prescribed swim without
a controller computes once per step (:mod:`symfish.swim.step`).

In the model's own water those two blocks come from the chain's composite inertias
(:func:`composite_blocks`, the composite-rigid-body recursion on the same link inertias, added
mass included, as the head-frame pass): on ``paper_fish_3d`` 635 instead of 1435 instructions
for both blocks, the same values to rounding (≤ 5e-16 apart).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np

from symfish.compile.functionset import Dynamics
from symfish.compile.spatial_algebra import DHRow, LinkBody, _dh_joints, _sincos, _to_parent
from symfish.swim.base6 import EulerMap, euler_map
from symfish.swim.coefficient_loads import CoefficientLoads
from symfish.swim.ldl import ldl_factor, ldl_solve, spd_solve
from symfish.swim.loads import Water

__all__ = ["LevelFrameEquations", "composite_blocks"]

NB = 6


@dataclass(frozen=True)
class _Frame:
    """One base pose seen as the level fish at the origin: ``G``, ``q₀``, ``u₀ = G q̇``, the head's
    up ``Rᵀ e_z`` and the water's generalised forces ``Q(q₀, u₀)`` there."""

    G: EulerMap
    q0: ca.SX
    u0: ca.SX
    up: ca.SX
    Q0: ca.SX


@dataclass(frozen=True)
class LevelFrameEquations:
    """Eq 3 of a 6-DOF base in the level frame (module docstring); ``joint_terms`` the cached
    terms of the joint angles (:meth:`joint_terms_of`), or ``None`` to compute them here."""

    dyn: Dynamics
    water: Water
    coef: ca.SX
    joint_terms: ca.SX | None = None
    #: the model's chain (DH rows, link bodies) whose composite inertias give ``D(q₀)``'s base and
    #: joint-base blocks (:func:`composite_blocks`), or ``None``: from ``dyn.mass_matrix``
    chain: tuple[Sequence[DHRow], Sequence[LinkBody]] | None = None
    #: whether a prescribed swim's terms of the joint angles alone can be cached between steps
    time_terms: ClassVar[bool] = True

    @property
    def _loads(self) -> CoefficientLoads | None:
        return self.water.loads

    def joint_terms_of(self, qj: ca.SX) -> ca.SX:
        """The terms of the joint angles alone: ``D(q₀)``'s base block as its LDLᵀ factors
        (L below the diagonal by rows, then d) and the joint-base block ``D_jb`` (by columns)."""
        if self.chain is not None and not self._loads:
            D_bb, D_jb = composite_blocks(*self.chain, qj)
        else:
            q0 = ca.vertcat(ca.SX.zeros(NB), qj)
            D0 = self._loads.mass_matrix(q0, self.coef) if self._loads else self.dyn.mass_matrix(q0)
            D_bb, D_jb = D0[:NB, :NB], D0[NB:, :NB]
        Lm, d = ldl_factor(D_bb)
        return ca.vertcat(*[Lm[i][j] for i in range(NB) for j in range(i)], *d, ca.vec(D_jb))

    def _frame(self, q: ca.SX, dq: ca.SX) -> _Frame:
        G = euler_map(q[:NB], q.numel() - NB)
        q0, u0, up = ca.vertcat(ca.SX.zeros(NB), q[NB:]), G.apply(dq), G.R[2, :].T
        Q0 = self._loads.hydro(q0, u0, self.coef) if self._loads else self.water.hydro(q0, u0)
        return _Frame(G, q0, u0, up, Q0)

    def _rnea(self, f: _Frame, qj: ca.SX, du: ca.SX, w: ca.SX) -> tuple[ca.SX, ca.SX]:
        """The head-frame Newton–Euler pass: (generalised forces, link twists)."""
        if self._loads:
            return self._loads.body_dynamics(qj, f.u0, du, f.up, w, self.coef)
        return self.dyn.inverse_dynamics_body(qj, f.u0, du, f.up, w)

    def _residual(self, f: _Frame, qj: ca.SX, du: ca.SX) -> ca.SX:
        """``D(q₀) du + b − Q`` (in ``u``'s order) for ``du = (0, q̈_j)`` or 0."""
        none = ca.SX.zeros(6, qj.numel() + 1)
        if self.water.links is None:
            return self._rnea(f, qj, du, none)[0] - f.Q0
        twists = self._rnea(f, qj, du, none)[1]
        w = self.water.links(twists, self.coef) if self._loads else self.water.links(twists)
        return self._rnea(f, qj, du, w)[0]

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q) with the joints' accelerations given."""
        f, qj = self._frame(q, dq), q[NB:]
        terms = self.joint_terms if self.joint_terms is not None else self.joint_terms_of(qj)
        Lm, d, D_jb = _unpack(terms, qj.numel())
        rn = self._residual(f, qj, ca.vertcat(ca.SX.zeros(NB), ddq_j))  # (D_bj q̈_j + b_b − Q_b, D_jj q̈_j + b_j − Q_j)
        ab = ldl_solve(Lm, d, -rn[:NB])  # u̇ of the head
        tau = D_jb @ ab + rn[NB:]
        return tau, f.G.inverse(ca.vertcat(ab, ddq_j) - f.G.rate(dq))[:NB], f.G.transpose(f.Q0)

    def driven(self, q: ca.SX, dq: ca.SX, tau: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(q̈, Q) with the joint torques given."""
        f, qj, nq = self._frame(q, dq), q[NB:], q.numel()
        none = ca.SX.zeros(6, qj.numel() + 1)
        if self._loads:  # runtime coefficients blend D: factorise it
            D0 = self._loads.mass_matrix(f.q0, self.coef)
            a = spd_solve(D0, ca.vertcat(ca.SX.zeros(NB), tau) - self._residual(f, qj, ca.SX.zeros(nq)))
        elif self.water.links is None:  # articulated bodies, the caller's water as generalised forces
            a = self.dyn.forward_dynamics_body(qj, f.u0, tau, f.up, none, f.Q0)
        else:  # articulated bodies, the model's water as the links' wrenches
            twists = self._rnea(f, qj, ca.SX.zeros(nq), none)[1]
            a = self.dyn.forward_dynamics_body(qj, f.u0, tau, f.up, self.water.links(twists), ca.SX.zeros(nq))
        return f.G.inverse(a - f.G.rate(dq)), f.G.transpose(f.Q0)


#: the head's twist ``(ω, v)`` from the level fish's speeds ``u = (v, ω_z, ω_y, ω_x)``: ``ν_i = u_{_TWIST[i]}``
_TWIST = (5, 4, 3, 0, 1, 2)
_U = tuple(_TWIST.index(a) for a in range(NB))  #: and back: ``u_a = ν_{_U[a]}``


def composite_blocks(dh: Sequence[DHRow], bodies: Sequence[LinkBody], qj: ca.SX) -> tuple[ca.SX, ca.SX]:
    """``D(q₀)``'s base block (6×6) and joint-base block (n×6), in ``u``'s order, from the chain's
    composite inertias: ``I_c,k−1 = M_k−1 + X_kᵀ I_c,k X_k`` from the tail (``X_k`` joint k's
    motion transform parent → child, :func:`symfish.compile.spatial_algebra._to_child`), ``D_bb``
    the head's ``I_c,0``, joint k's row of ``D_jb`` its ``I_c,k S_k`` carried to the head.
    ``X_k = Rx(α) T(a, 0, d) Rz(θ0 + q_k)``: the constant part's congruence, then the turn's;
    each symmetric product formed once per pair of entries."""
    Ic = [ca.SX(ca.DM(ca.sparsify(ca.DM(b.spatial_inertia)))) for b in bodies]
    for k in reversed(range(len(dh))):
        theta0, d, a, alpha = dh[k]
        turn = theta0 + qj[k]
        rotated = _congruence(_congruence(Ic[k + 1], ca.DM(ca.sparsify(ca.DM(_fixed(a, d, alpha))))), _rz6(turn))
        Ic[k] = Ic[k] + rotated
    joints = _dh_joints(dh, qj)
    D_bb = ca.SX(NB, NB)
    for i in range(NB):
        for j in range(NB):
            D_bb[i, j] = Ic[0][_U[i], _U[j]]
    D_jb = ca.SX(len(dh), NB)
    for k, (_R, _p, S) in enumerate(joints):
        f = Ic[k + 1] @ ca.DM(S)
        for R, p, _S in reversed(joints[: k + 1]):
            f = _to_parent(R, p, f)
        for j in range(NB):
            D_jb[k, j] = f[_U[j]]
    return D_bb, D_jb


def _fixed(a: float, d: float, alpha: float) -> np.ndarray:
    """The constant part of a DH joint's motion transform: ``Rx(α)ᵀ`` after the offset ``(a, 0, d)``."""
    s, c = _sincos(alpha)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    T = np.eye(6)
    T[3:, :3] = -np.array([[0.0, -d, 0.0], [d, 0.0, -a], [0.0, a, 0.0]])  # v + ω × r, r = (a, 0, d)
    return np.kron(np.eye(2), R.T) @ T


def _rz6(angle: ca.SX) -> ca.SX:
    """``diag(Rz(angle)ᵀ, Rz(angle)ᵀ)``."""
    c, s = ca.cos(angle), ca.sin(angle)
    Rt = ca.SX.eye(3)
    Rt[0, 0], Rt[0, 1], Rt[1, 0], Rt[1, 1] = c, s, -s, c
    return ca.diagcat(Rt, Rt)


def _congruence(M: ca.SX, X: ca.SX | ca.DM) -> ca.SX:
    """``Xᵀ M X`` of a symmetric ``M``, each pair of entries formed once."""
    Y = M @ X
    out = ca.SX(NB, NB)
    for i in range(NB):
        for j in range(i, NB):
            out[i, j] = ca.dot(X[:, i], Y[:, j])
            out[j, i] = out[i, j]
    return out


def _unpack(terms: ca.SX, nj: int) -> tuple[list[list], list, ca.SX]:
    """:meth:`LevelFrameEquations.joint_terms_of`' vector back to (L, d, D_jb)."""
    Lm: list[list] = [[None] * NB for _ in range(NB)]
    k = 0
    for i in range(NB):
        for j in range(i):
            Lm[i][j], k = terms[k], k + 1
    return Lm, [terms[k + i] for i in range(NB)], ca.reshape(terms[k + NB : k + NB + NB * nj], nj, NB)
