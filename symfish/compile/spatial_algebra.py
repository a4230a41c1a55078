"""Spatial algebra of a DH chain in CasADi SX: link bodies in numbers (:class:`LinkBody`), joint
transforms from DH rows, motion and force cross products, frame changes and a body's force, shared
by the recursive Newton–Euler (:mod:`symfish.compile.rnea`) and articulated-body (:mod:`symfish.compile.aba`) passes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.derive.chain import quarter_turns
from symfish.infra.errors import DerivationError

__all__ = ["Joint", "Body", "DHRow", "LinkBody"]


Joint = tuple[ca.SX, ca.SX, np.ndarray]


Body = tuple[np.ndarray, np.ndarray, float, np.ndarray, float] | None


_AXES = {"X": 0, "Y": 1, "Z": 2}


_BASES = {"planar": ("PX", "PY", "RZ"), "6dof": ("PX", "PY", "PZ", "RZ", "RY", "RX")}


def _skew(c: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def _inertia_at(point: np.ndarray, rotational: np.ndarray, linear: np.ndarray) -> np.ndarray:
    """6×6 inertia of ``½ ωᵀ I ω + ½ v_pᵀ M v_p`` with ``v_p = v + ω × point``."""
    B = np.eye(6)
    B[3:, :3] = -_skew(point)
    return B.T @ np.block([[rotational, np.zeros((3, 3))], [np.zeros((3, 3)), linear]]) @ B


#: one DH row (θ0, d, a, α): rad, m, m, rad
DHRow = tuple[float, float, float, float]


@dataclass(frozen=True)
class LinkBody:
    """One link's inertial data in numbers (SI), in the link's DH frame.

    ``mass_kg`` at ``com_m`` with ``inertia_kg_m2`` (3×3) about the COM; the
    entrained water at ``centre_m`` with diagonal ``added_mass_kg`` (kg, along
    the frame's x, y, z) and ``added_inertia_kg_m2`` (kg·m², about x, y, z);
    ``weight_N`` the net downward force (gravity minus buoyancy) at the COM;
    ``buoyancy_N`` (``ρ g V``) at ``buoyancy_offset_m`` from the COM adds a couple.
    """

    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kg_m2: np.ndarray
    centre_m: tuple[float, float, float]
    added_mass_kg: tuple[float, float, float]
    added_inertia_kg_m2: tuple[float, float, float]
    weight_N: float
    buoyancy_N: float = 0.0
    buoyancy_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def spatial_inertia(self) -> np.ndarray:
        """Constant 6×6 spatial inertia of the link and its water (angular, linear; about the origin)."""
        M = _inertia_at(np.array(self.com_m), np.asarray(self.inertia_kg_m2), self.mass_kg * np.eye(3))
        return M + _inertia_at(np.array(self.centre_m), np.diag(self.added_inertia_kg_m2), np.diag(self.added_mass_kg))


def _sincos(angle: float) -> tuple[float, float]:
    """(sin, cos) of a constant angle, exact at multiples of π/2 (so cos(π/2) is 0, not 6e-17)."""
    k = quarter_turns(angle)
    if k is None:
        return math.sin(angle), math.cos(angle)
    return ((0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0))[k % 4]


def _rot(axis: int, angle: ca.SX | float) -> ca.SX:
    if isinstance(angle, float | int):
        s, c = _sincos(float(angle))
    else:
        c, s = ca.cos(angle), ca.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = ca.SX.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _cross(a: ca.SX, b: ca.SX) -> ca.SX:
    return ca.cross(a, b)


def _motion_cross(v: ca.SX, m: ca.SX) -> ca.SX:
    """``v ×m m`` for spatial motion vectors (ω, v)."""
    return ca.vertcat(_cross(v[:3], m[:3]), _cross(v[:3], m[3:]) + _cross(v[3:], m[:3]))


def _joints(base: str, dh: Sequence[DHRow], q: ca.SX) -> list[Joint]:
    """Per joint: rotation R and offset p of the child frame in the parent, and S (child frame)."""
    out: list[Joint] = []
    for k, kind in enumerate(_BASES[base]):
        axis, S = _AXES[kind[1]], np.zeros(6)
        if kind[0] == "P":
            p = ca.SX.zeros(3)
            p[axis] = q[k]
            S[3 + axis] = 1.0
            out.append((ca.SX.eye(3), p, S))
        else:
            S[axis] = 1.0
            out.append((_rot(axis, q[k]), ca.SX.zeros(3), S))
    return out + _dh_joints(dh, q[len(out) :])


def _dh_joints(dh: Sequence[DHRow], qj: ca.SX) -> list[Joint]:
    """:func:`_joints` of the DH rows alone (``qj`` the joint angles, rad)."""
    out: list[Joint] = []
    for i, (theta0, d, a, alpha) in enumerate(dh):
        Rz = _rot(2, theta0 + qj[i])
        R = Rz @ _rot(0, alpha) if alpha else Rz
        p = Rz @ ca.vertcat(a, 0.0, d)
        sa, cal = _sincos(alpha)
        out.append((R, p, np.array([0.0, sa, cal, 0.0, a * cal, -a * sa])))
    return out


def _to_child(R: ca.SX, p: ca.SX, m: ca.SX) -> ca.SX:
    """Motion vector (ω, v) at the parent origin → child frame and origin."""
    w = R.T @ m[:3]
    return ca.vertcat(w, R.T @ (m[3:] + _cross(m[:3], p)))


def _to_parent(R: ca.SX, p: ca.SX, f: ca.SX) -> ca.SX:
    """Force vector (n, f) at the child origin → parent frame and origin."""
    lin = R @ f[3:]
    return ca.vertcat(R @ f[:3] + _cross(p, lin), lin)


def _velocity_product(v: ca.SX, M: np.ndarray) -> ca.SX:
    """``v ×* (M v)`` for a spatial inertia whose linear block is diagonal (N, N·m).

    The linear part enters as the Munk term ``v × (diag(m) v) = (v₂v₃(m₃−m₂), …)``,
    so a pure translation of a rigid body (m₁ = m₂ = m₃) gives exactly zero, not
    rounding noise.
    """
    if np.count_nonzero(M[3:, 3:] - np.diag(np.diag(M[3:, 3:]))):
        raise DerivationError("RNEA needs a diagonal linear inertia block (link frame)")
    w, vl, m = v[:3], v[3:], np.diag(M[3:, 3:])
    f = ca.DM(ca.sparsify(ca.DM(M))) @ v
    munk = ca.vertcat(vl[1] * vl[2] * (m[2] - m[1]), vl[2] * vl[0] * (m[0] - m[2]), vl[0] * vl[1] * (m[1] - m[0]))
    coupling = ca.DM(ca.sparsify(ca.DM(M[3:, :3]))) @ w  # linear force from ω
    return ca.vertcat(_cross(w, f[:3]) + _cross(vl, coupling) + munk, _cross(w, f[3:]))


def _body_force(body: Body, v: ca.SX, a: ca.SX, up: ca.SX) -> ca.SX:
    """The wrench (n, f) a body needs at its frame origin: ``M a + v ×* M v`` less weight and buoyancy."""
    if body is None:
        return ca.SX.zeros(6)
    M, com, weight, offset, buoyancy = body
    gravity = -weight * up
    f = (
        ca.DM(ca.sparsify(ca.DM(M))) @ a
        + _velocity_product(v, M)
        - ca.vertcat(_cross(ca.SX(ca.DM(com)), gravity), gravity)
    )
    if buoyancy and np.any(offset):
        f = f - ca.vertcat(_cross(ca.SX(ca.DM(offset)), buoyancy * up), ca.SX.zeros(3))
    return f
