"""A long chain's compiled functions built in CasADi SX from its numbers, without translating SymEngine.

Beyond :data:`NATIVE_MIN_JOINTS` joints translating the symbolic D (and T and the
kinematics) to SX through SymEngine's CSE costs seconds (12 joints: ~8 s, against
0.2 s for the symbolic D itself), so :func:`symfish.compile.functions.compile_dynamics`
builds the same functions here from the chain's DH rows and link bodies in numbers
(:func:`symfish.compile.functions.chain_numbers`), with the spatial algebra the
recursive Newton–Euler uses (:mod:`symfish.compile.spatial_algebra`):

* frames ``T_i = T_{i-1} (R_i, p_i)`` of the base and DH joints, and each link's
  body twist ``(ω, v)`` propagated from ``q̇`` (its frame, about its origin);
* ``D = ∂τ/∂q̈`` of the RNEA ``τ(q, q̇, q̈)`` (τ is linear in q̈; the upper
  triangle, mirrored, so D is exactly symmetric), ``c = τ(q, 0, 0)``,
  ``h + c = τ(q, q̇, 0)``;
* ``T = ½ Σ νᵢᵀ Mᵢ νᵢ`` from the twists and the links' spatial inertias (water
  included), ``P = Σ w_i z_com,i − B_i (R_i b_i)_z`` from the frames, as in
  :mod:`symfish.derive.dynamics`;
* the Jacobians by CasADi AD of the COM positions (world) and of the twists
  (body frame, then rotated to the world), as :mod:`symfish.derive.kinematics` defines them.

The results equal the translated route's to rounding (tests compare both at the
same chains, and against Pinocchio).
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from symfish.compile.rnea import rnea_tau
from symfish.compile.spatial_algebra import _BASES, Body, DHRow, LinkBody, _joints, _to_child

__all__ = ["NATIVE_MIN_JOINTS", "NativeChain"]

#: from this many joints on, compile_dynamics builds the functions here (the bundled models have ≤ 5 joints)
NATIVE_MIN_JOINTS = 7


class NativeChain:
    """SX expressions of one chain's dynamics and kinematics in ``q``, ``dq``, ``ddq`` (SI)."""

    def __init__(
        self, base: str, dh: Sequence[DHRow], bodies: Sequence[LinkBody], q: ca.SX, dq: ca.SX, ddq: ca.SX
    ) -> None:
        n_base = len(_BASES[base])
        self.nq = n_base + len(dh)
        self.q, self.dq, self.ddq = q, dq, ddq
        joints = _joints(base, dh, self.q)
        carried: list[Body] = [None] * (n_base - 1)
        carried += [
            (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N)
            for b in bodies
        ]
        self.tau = rnea_tau(joints, carried, self.dq, self.ddq)
        self.rotations, self.origins, twists = _frames_and_twists(joints, self.dq)
        self.rotations, self.origins = self.rotations[n_base - 1 :], self.origins[n_base - 1 :]
        self.twists = twists[n_base - 1 :]
        self.bodies = list(bodies)

    def mass_upper(self) -> ca.SX:
        """The upper triangle of D(q), row by row (a column), from ``∂τ/∂q̈``."""
        J = ca.jacobian(self.tau, self.ddq)
        return ca.vertcat(*[J[i, j] for i in range(self.nq) for j in range(i, self.nq)])

    def at(self, dq: float | None, ddq: float | None) -> ca.SX:
        """``τ`` with ``q̇`` and/or ``q̈`` set to zero (None keeps the symbol)."""
        zero = ca.SX.zeros(self.nq)
        olds = [s for s, v in ((self.dq, dq), (self.ddq, ddq)) if v is not None]
        return ca.substitute([self.tau], olds, [zero] * len(olds))[0] if olds else self.tau

    def points(self, key: str) -> list[ca.SX]:
        """World positions (3×1, m) of each link's ``com`` or ``centre``."""
        return [
            o + R @ ca.DM(getattr(b, f"{key}_m"))
            for R, o, b in zip(self.rotations, self.origins, self.bodies, strict=True)
        ]

    def kinetic_energy(self) -> ca.SX:
        """``T = ½ Σ νᵀ M ν`` (J) over the links, water included."""
        terms = [
            ca.bilin(ca.SX(ca.DM(b.spatial_inertia)), ca.vertcat(w, v), ca.vertcat(w, v))
            for (w, v), b in zip(self.twists, self.bodies, strict=True)
        ]
        return ca.sum1(ca.vertcat(*terms)) / 2

    def potential_energy(self) -> ca.SX:
        """``P = Σ w_i z_com,i − B_i (R_i b_i)_z`` (J)."""
        P = ca.SX(0)
        for R, com, b in zip(self.rotations, self.points("com"), self.bodies, strict=True):
            P += b.weight_N * com[2]
            if b.buoyancy_N and any(b.buoyancy_offset_m):
                P -= b.buoyancy_N * (R[2, :] @ ca.DM(b.buoyancy_offset_m))
        return P

    def body_jacobians(self, key: str | None) -> list[ca.SX]:
        """Body-frame Jacobians (3×nq) of each link's ω (``key`` None) or of its point's velocity."""
        out = []
        for (w, v), b in zip(self.twists, self.bodies, strict=True):
            x = w if key is None else v + ca.cross(w, ca.SX(ca.DM(getattr(b, f"{key}_m"))))
            out.append(ca.jacobian(x, self.dq))
        return out


def _frames_and_twists(joints, dq: ca.SX) -> tuple[list[ca.SX], list[ca.SX], list[tuple[ca.SX, ca.SX]]]:  # noqa: ANN001
    """World rotation and origin of each joint's child frame, and its body twist (ω, v)."""
    R, o, m = ca.SX.eye(3), ca.SX.zeros(3), ca.SX.zeros(6)
    rotations, origins, twists = [], [], []
    for k, (Rk, pk, S) in enumerate(joints):
        o = o + R @ pk
        R = R @ Rk
        m = _to_child(Rk, pk, m) + ca.SX(ca.DM(S)) * dq[k]
        rotations.append(R)
        origins.append(o)
        twists.append((m[:3], m[3:]))
    return rotations, origins, twists
