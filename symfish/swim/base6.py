"""The 6-DOF base's loads evaluated in the head's own frame, mapped by the Euler-rate matrix.

The kinetic energy and the water loads of a free fish do not depend on where
it is or which way it points (still water): only the weight does. With
``q = (p, ψ, θ, φ, q_j)`` the head's body twist is ``ν = (Rᵀ ṗ, W q̇_a)``
(``q̇_a = (ψ̇, θ̇, φ̇)``, ``W`` the Z-Y-X Euler-rate matrix), and the same twist
is the motion of the fish placed at the origin, level, with the generalised
speeds ``u₀ = G q̇``, ``G = diag(Rᵀ, S W, 1)``, ``S`` reordering
``(ω_x, ω_y, ω_z)`` into the zero pose's ``(ψ̇, θ̇, φ̇)``. Hence

``D(q) = Gᵀ D(q₀) G``,  ``Q(q, q̇) = Gᵀ Q(q₀, G q̇)``,  ``q₀ = (0, q_j)``,

and ``D(q) q̈ = r`` becomes ``D(q₀) (G q̈) = G⁻ᵀ r``: the mass matrix and
the hydrodynamic forces are those of the level fish at the origin (no
base-angle trigonometry: 1.5 k instead of 2.3 k instructions for the base
rows of paper_fish_3d's D, 1.9 k instead of 2.8 k for its water loads), and
``G⁻¹`` is explicit (``R``, and ``W⁻¹`` with its ``1/cos θ``: the Euler
singularity, kept away by :mod:`symfish.swim.simulate`). The bias is the
head-frame Newton–Euler pass at the twist ``u = G q̇``
(``inverse_dynamics_body``, gravity along ``Rᵀ e_z``), which makes the
equations ``D(q₀) u̇ + b = Q + (0, τ)`` in ``u``; :meth:`EulerMap.rate` gives
the ``Ġ q̇`` that turns ``u̇`` back into ``q̈ = G⁻¹ (u̇ − Ġ q̇)``. The model's
water enters that pass link by link in the links' frames. Used by
:mod:`symfish.swim.level_frame` for every 6-DOF swim; the planar base
uses ``D``, ``Q`` directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from symfish.swim.ldl import exact_reciprocal

__all__ = ["EulerMap", "euler_map"]


@dataclass(frozen=True)
class EulerMap:
    """``G`` of the module docstring at one base pose: apply G, G⁻¹, G⁻ᵀ and Gᵀ to nq-vectors."""

    R: ca.SX
    W: ca.SX
    W_inv: ca.SX
    n_joints: int
    angles: tuple[ca.SX, ca.SX, ca.SX, ca.SX]  #: (cos θ, sin θ, cos φ, sin φ)

    def _blocks(self, v: ca.SX, lin: ca.SX, ang: ca.SX) -> ca.SX:
        return ca.vertcat(lin @ v[:3], ang @ v[3:6], v[6:])

    def apply(self, dq: ca.SX) -> ca.SX:
        """``u₀ = G q̇``."""
        return self._blocks(dq, self.R.T, _S @ self.W)

    def inverse(self, u: ca.SX) -> ca.SX:
        """``G⁻¹ u``."""
        return self._blocks(u, self.R, self.W_inv @ _S.T)

    def inverse_transpose(self, f: ca.SX) -> ca.SX:
        """``G⁻ᵀ f``."""
        return self._blocks(f, self.R.T, _S @ self.W_inv.T)

    def transpose(self, f: ca.SX) -> ca.SX:
        """``Gᵀ f``."""
        return self._blocks(f, self.R, self.W.T @ _S.T)

    def matrix(self) -> ca.SX:
        """``G`` itself (nq × nq)."""
        return ca.diagcat(self.R.T, _S @ self.W, ca.SX.eye(self.n_joints))

    def rate(self, dq: ca.SX) -> ca.SX:
        """``Ġ q̇``, so that ``d/dt (G q̇) = G q̈ + Ġ q̇``: ``(−ω × Rᵀ ṗ, S Ẇ q̇_a, 0)``."""
        w, v = self.W @ dq[3:6], self.R.T @ dq[:3]
        return ca.vertcat(-ca.cross(w, v), _S @ self.W_dot(dq[3:6]), ca.SX.zeros(self.n_joints))

    def W_dot(self, rates: ca.SX) -> ca.SX:
        """``Ẇ q̇_a`` for Euler rates ``q̇_a = (ψ̇, θ̇, φ̇)`` (rad/s²)."""
        dpsi, dth, dph = rates[0], rates[1], rates[2]
        cth, sth, cph, sph = self.angles
        return ca.vertcat(
            -cth * dth * dpsi,
            (cph * cth * dph - sph * sth * dth) * dpsi - sph * dph * dth,
            (-sph * cth * dph - cph * sth * dth) * dpsi - cph * dph * dth,
        )


#: (ω_x, ω_y, ω_z) → the zero pose's Euler rates (ψ̇, θ̇, φ̇)
_S = ca.DM([[0, 0, 1], [0, 1, 0], [1, 0, 0]])


def euler_map(qb: ca.SX, n_joints: int) -> EulerMap:
    """``G`` at base coordinates ``qb = (x, y, z, ψ, θ, φ)`` (m, rad)."""
    psi, theta, phi = qb[3], qb[4], qb[5]
    cps, sps, cth, sth, cph, sph = (ca.cos(psi), ca.sin(psi), ca.cos(theta), ca.sin(theta), ca.cos(phi), ca.sin(phi))
    Rz = ca.vertcat(ca.horzcat(cps, -sps, 0), ca.horzcat(sps, cps, 0), ca.horzcat(0, 0, 1))
    Ry = ca.vertcat(ca.horzcat(cth, 0, sth), ca.horzcat(0, 1, 0), ca.horzcat(-sth, 0, cth))
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cph, -sph), ca.horzcat(0, sph, cph))
    # ω_body = W (ψ̇, θ̇, φ̇)
    W = ca.vertcat(ca.horzcat(-sth, 0, 1), ca.horzcat(sph * cth, cph, 0), ca.horzcat(cph * cth, -sph, 0))
    sec = exact_reciprocal(cth)  # one division for W⁻¹'s four: x·(1/cos θ) for x/cos θ, the same to rounding
    W_inv = ca.vertcat(
        ca.horzcat(0, sph * sec, cph * sec), ca.horzcat(0, cph, -sph), ca.horzcat(1, sph * sth * sec, cph * sth * sec)
    )
    return EulerMap(Rz @ Ry @ Rx, W, W_inv, n_joints, (cth, sth, cph, sph))
