"""The 6-DOF base's equations of motion, its loads in the head's own frame.

:mod:`symfish.swim.base6`: with ``u = G q̇`` the equations are
``D(q₀) u̇ + b(q_j, u, Rᵀe_z) = Q(q₀, u) + (0, τ)``, ``b`` the head-frame
recursive Newton–Euler bias (``inverse_dynamics_body``: gravity and buoyancy
along the head frame's up), and ``q̈ = G⁻¹ (u̇ − Ġ q̇)``. The model's own
water (``water.links``) enters that pass as each link's wrench in its frame,
from the twists of the same pass (:func:`symfish.water.hydro.build_link_water`), and a
prescribed swim reports its generalised force ``Q`` as the pass without those wrenches less the
pass with them (no second evaluation of the water); a caller's ``hydro`` Function enters as
``Q(q₀, u)``. ``D(q₀)`` and the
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
mass included, as the head-frame pass): on ``paper_fish_3d`` 477 instead of 1435 instructions
for both blocks, the same values to rounding (≤ 5e-16 apart).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca

from symfish.compile.aba import _congruence, _fixed_transform, _turned, _turned_force, articulated_body
from symfish.compile.functionset import Dynamics
from symfish.compile.spatial_algebra import DHRow, LinkBody, _dh_joints
from symfish.swim.base6 import EulerMap, euler_map
from symfish.swim.coefficient_loads import CoefficientLoads
from symfish.swim.ldl import ldl_factor, ldl_solve_reciprocals, reciprocals, spd_solve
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
    #: the model's chain (DH rows, link bodies) whose articulated-body pass is ``dyn``'s
    #: ``forward_dynamics_body``, or ``None``: servo-driven joints in the model's own water then
    #: take that pass inline (:func:`symfish.compile.aba.articulated_body`), its forward pass's
    #: twists also the water's; otherwise the Function, the water's twists from the RNEA
    articulated: tuple[Sequence[DHRow], Sequence[LinkBody]] | None = None
    #: whether a prescribed swim's terms of the joint angles alone can be cached between steps
    time_terms: ClassVar[bool] = True

    @property
    def _loads(self) -> CoefficientLoads | None:
        return self.water.loads

    def joint_terms_of(self, qj: ca.SX) -> ca.SX:
        """The terms of the joint angles alone: ``D(q₀)``'s base block as its LDLᵀ factors
        (L below the diagonal by rows, then the diagonal's reciprocals ``1/d``: the step's solve
        multiplies, :func:`~symfish.swim.ldl.ldl_solve_reciprocals`) and the joint-base block
        ``D_jb`` (by columns)."""
        if self.chain is not None and not self._loads:
            D_bb, D_jb = composite_blocks(*self.chain, qj)
        else:
            q0 = ca.vertcat(ca.SX.zeros(NB), qj)
            D0 = self._loads.mass_matrix(q0, self.coef) if self._loads else self.dyn.mass_matrix(q0)
            D_bb, D_jb = D0[:NB, :NB], D0[NB:, :NB]
        Lm, d = ldl_factor(D_bb)
        return ca.vertcat(*[Lm[i][j] for i in range(NB) for j in range(i)], *reciprocals(d), ca.vec(D_jb))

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
        return self._residual_and_water(f, qj, du)[0]

    def _residual_and_water(self, f: _Frame, qj: ca.SX, du: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(:meth:`_residual`, ``Q(q₀, u₀)``), both in ``u``'s order. Where the model's water enters
        the pass as the links' wrenches, ``Q`` is the pass without them less the pass with them at
        the same ``du`` (the pass is linear in the wrenches; the same generalised force as ``Q0`` to
        rounding, ``tests/swim/test_level_frame.py``): one forward sweep and one evaluation of the
        water for both, not the water's Function again; else ``f.Q0``."""
        none = ca.SX.zeros(6, qj.numel() + 1)
        if self.water.links is None:
            return self._rnea(f, qj, du, none)[0] - f.Q0, f.Q0
        bare, twists = self._rnea(f, qj, du, none)
        w = self.water.links(twists, self.coef) if self._loads else self.water.links(twists)
        rn = self._rnea(f, qj, du, w)[0]
        return rn, bare - rn

    def prescribed(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(τ, q̈_b, Q) with the joints' accelerations given."""
        f, qj = self._frame(q, dq), q[NB:]
        terms = self.joint_terms if self.joint_terms is not None else self.joint_terms_of(qj)
        Lm, r, D_jb = _unpack(terms, qj.numel())
        du = ca.vertcat(ca.SX.zeros(NB), ddq_j)
        rn, Q0 = self._residual_and_water(f, qj, du)  # rn: (D_bj q̈_j + b_b − Q_b, D_jj q̈_j + b_j − Q_j)
        ab = ldl_solve_reciprocals(Lm, r, -rn[:NB])  # u̇ of the head
        tau = D_jb @ ab + rn[NB:]
        return tau, f.G.inverse(ca.vertcat(ab, ddq_j) - f.G.rate(dq))[:NB], f.G.transpose(Q0)

    def driven(self, q: ca.SX, dq: ca.SX, tau: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(q̈, Q) with the joint torques given."""
        f, qj, nq = self._frame(q, dq), q[NB:], q.numel()
        none = ca.SX.zeros(6, qj.numel() + 1)
        if self._loads:  # runtime coefficients blend D: factorise it
            D0 = self._loads.mass_matrix(f.q0, self.coef)
            a = spd_solve(D0, ca.vertcat(ca.SX.zeros(NB), tau) - self._residual(f, qj, ca.SX.zeros(nq)))
        elif self.water.links is None:  # articulated bodies, the caller's water as generalised forces
            a = self.dyn.forward_dynamics_body(qj, f.u0, tau, f.up, none, f.Q0)
        elif self.articulated is not None:  # the model's water from the pass's own twists
            a = articulated_body(*self.articulated, qj, f.u0, tau, f.up, self.water.links, ca.SX.zeros(nq))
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
    motion transform parent → child), ``D_bb`` the head's ``I_c,0``, joint k's row of ``D_jb`` its
    ``I_c,k S_k`` carried to the head. ``X_k = X_c X_z(θ0 + q_k)`` is applied as the
    articulated-body pass applies it (:mod:`symfish.compile.aba`): the constant factor over its
    nonzeros, then the turn's rows and columns, the symmetric 2×2 blocks by the double angle."""
    joints = _dh_joints(dh, qj)
    fixed = [_fixed_transform(a, d, alpha) for _theta0, d, a, alpha in dh]
    turns = [(R[0, 0], R[1, 0]) for R, _p, _S in joints]  # R_z(θ)'s (cos θ, sin θ): R = R_z Rₓ(α)
    Ic = [ca.SX(ca.DM(ca.sparsify(ca.DM(b.spatial_inertia)))) for b in bodies]
    for k in reversed(range(len(dh))):
        Ic[k] = Ic[k] + _turned(_congruence(Ic[k + 1], fixed[k]), *turns[k])
    D_bb = ca.SX(NB, NB)
    for i in range(NB):
        for j in range(NB):
            D_bb[i, j] = Ic[0][_U[i], _U[j]]
    D_jb = ca.SX(len(dh), NB)
    for k, (_R, _p, S) in enumerate(joints):
        f = Ic[k + 1] @ ca.DM(S)
        for m in range(k, -1, -1):  # X_mᵀ f = X_zᵀ (X_cᵀ f), joint by joint to the head
            f = _turned_force(ca.DM(ca.sparsify(ca.DM(fixed[m]))).T @ f, *turns[m])
        for j in range(NB):
            D_jb[k, j] = f[_U[j]]
    return D_bb, D_jb


def _unpack(terms: ca.SX, nj: int) -> tuple[list[list], list, ca.SX]:
    """:meth:`LevelFrameEquations.joint_terms_of`' vector back to (L, 1/d, D_jb)."""
    Lm: list[list] = [[None] * NB for _ in range(NB)]
    k = 0
    for i in range(NB):
        for j in range(i):
            Lm[i][j], k = terms[k], k + 1
    return Lm, [terms[k + i] for i in range(NB)], ca.reshape(terms[k + NB : k + NB + NB * nj], nj, NB)
