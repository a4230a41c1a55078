"""Lagrange–Euler dynamics (SPEC eq 1–3) from the chain's kinematics.

``D(q) q̈ + h(q, q̇) + c(q) = τ`` with

* ``D = Σ_links m Jv_comᵀ Jv_com + Jwᵀ I Jw + Jv_cᵀ M_a Jv_c + Jwᵀ I_a Jw``: the
  rigid bodies plus the entrained water (diagonal added mass ``M_a = (0,
  m_y, m_z)`` and added inertia ``I_a = (I_x, I_y, I_z)`` at each link's
  geometric centre, in the link frame, from the section's two extents:
  :func:`symfish.derive.params.entrained_water`);
* ``C(q, q̇) = ½ (Ḋ + ∂(D q̇)/∂q − ∂(D q̇)/∂qᵀ)``, the Christoffel form, so
  ``h = C q̇`` and ``Ḋ − 2C`` is skew-symmetric by construction;
* ``c = ∂P/∂q`` with ``P = Σ g (m_i z_com,i − ρ V_i z_cob,i)``: weight at
  each link's COM, buoyancy ``ρ g V_i`` at its centre of buoyancy
  (``Link.buoyancy_centre``), written as ``w_i z_com,i − B_i (R_i b_i)_z``
  with ``w_i = g (m_i − ρ V_i)``, ``B_i = ρ g V_i`` and ``b_i`` the centre of
  buoyancy minus the COM in frame i (so a link whose two centres coincide
  has exactly the COM-only term); ``c = 0`` in the horizontal plane.

No ``simplify`` is called; SymEngine differentiates, and expression size
stays polynomial in n because velocities are propagated recursively.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import symengine as se

from symfish.derive.chain import ChainParameters
from symfish.derive.kinematics import Kinematics, derive_kinematics
from symfish.derive.params import chain_parameters
from symfish.model.fish import FishModel

__all__ = ["SymbolicDynamics", "derive_dynamics", "derive_chain", "christoffel", "potential_energy"]


@dataclass(frozen=True)
class SymbolicDynamics:
    """D (nq×nq), c (nq×1) with their kinematics; h = C q̇ (nq×1) and C (nq×nq) on first use.

    ``h`` and ``C`` need derivatives of the whole of D, the costliest steps of
    a derivation (12 joints: D 0.15 s, h 16 s), and only display, goldens and
    short chains' ``bias`` need their symbolic form (the compiled functions
    build them from D by CasADi AD), so they are derived lazily.
    """

    model_name: str
    base: str
    kin: Kinematics
    params: ChainParameters
    D: se.DenseMatrix
    c: se.DenseMatrix

    @cached_property
    def h(self) -> se.DenseMatrix:
        """``h = C q̇ = ∂(D q̇)/∂q q̇ − ½ ∂(D q̇)/∂qᵀ q̇`` (symbolic; N·m or N)."""
        q, dq = se.DenseMatrix(list(self.kin.q)), se.DenseMatrix(list(self.kin.dq))
        Jb = (self.D * dq).jacobian(q)
        return Jb * dq - (Jb.T * dq) / 2

    @cached_property
    def C(self) -> se.DenseMatrix:  # noqa: N802  (the textbook name)
        """Christoffel-form ``C = ½ (Ḋ + ∂(D q̇)/∂q − ∂(D q̇)/∂qᵀ)`` (symbolic)."""
        nq = self.kin.n_q
        q, dq = se.DenseMatrix(list(self.kin.q)), se.DenseMatrix(list(self.kin.dq))
        Jb = (self.D * dq).jacobian(q)
        Ddot = se.zeros(nq, nq)
        for k in range(nq):
            Ddot += self.D.diff(self.kin.q[k]) * self.kin.dq[k]
        return (Ddot + Jb - Jb.T) / 2

    @property
    def n_q(self) -> int:
        """Number of generalised coordinates."""
        return self.kin.n_q


def _weighted_gram(J: se.DenseMatrix, weights: tuple[se.Basic, ...] | se.DenseMatrix) -> se.DenseMatrix:
    """``Jᵀ W J`` for a diagonal (tuple) or full 3×3 weight W."""
    W = weights if isinstance(weights, se.DenseMatrix) else se.diag(*weights)
    return J.T * (W * J)


def _mass_matrix(kin: Kinematics, params: ChainParameters) -> se.DenseMatrix:
    nq = kin.n_q
    D = se.zeros(nq, nq)
    for i, body in enumerate(params.bodies):
        D += body.mass * (kin.Jv_com[i].T * kin.Jv_com[i])  # world frame: no cos²+sin² terms
        D += _weighted_gram(kin.Jw_body[i], body.inertia)
        D += _weighted_gram(kin.Jv_centre[i], body.added_mass)
        D += _weighted_gram(kin.Jw_body[i], body.added_inertia)
    return se.DenseMatrix(nq, nq, [se.expand(e) if e.is_Number else e for e in D])


def potential_energy(kin: Kinematics, params: ChainParameters) -> se.Basic:
    """``P = Σ w_i z_com,i − B_i (R_i b_i)_z`` (J): weight at the COMs, buoyancy at the centres of buoyancy."""
    P = se.Integer(0)
    for i, body in enumerate(params.bodies):
        P += body.weight * kin.com[i][2]
        if body.buoyancy != 0:
            R = kin.frames[i][:3, :3]
            P -= body.buoyancy * (R[2, :] * body.buoyancy_offset)[0]
    return P


def derive_chain(model_name: str, base: str, params: ChainParameters) -> SymbolicDynamics:
    """Derive D, c (and, on first use, h and C) for a chain given its base type and parameters."""
    kin = derive_kinematics(base, params)
    D = _mass_matrix(kin, params)
    c = se.DenseMatrix([potential_energy(kin, params)]).jacobian(se.DenseMatrix(list(kin.q))).T
    return SymbolicDynamics(model_name, base, kin, params, D, c)


def derive_dynamics(model: FishModel, symbolic: bool = False, water: bool = True) -> SymbolicDynamics:
    """Derive the model's dynamics; parameters as numbers or (``symbolic``) as symbols."""
    return derive_chain(model.name, model.base, chain_parameters(model, symbolic, water))


def christoffel(dyn: SymbolicDynamics) -> list[list[list[se.Basic]]]:
    """The paper's coefficients ``h[i][k][m] = ∂D_ik/∂q_m − ½ ∂D_km/∂q_i`` (SPEC §2).

    ``h_i = Σ_km h[i][k][m] q̇_k q̇_m``. O(nq³) derivatives: for inspection,
    not used on the hot path.
    """
    nq, q, D = dyn.n_q, dyn.kin.q, dyn.D
    dD = [D.diff(qm) for qm in q]
    return [[[dD[m][i, k] - dD[i][k, m] / 2 for m in range(nq)] for k in range(nq)] for i in range(nq)]
