"""Recursive Newton–Euler of a planar chain whose joint axes are all vertical (every DH α = 0), in SX.

Such a chain moves in the horizontal plane, so only the in-plane parts of the
spatial vectors enter τ: twists and accelerations ``(ω_z, v_x, v_y)`` and
wrenches ``(n_z, f_x, f_y)`` in each link's frame about its origin, with the
in-plane 3×3 block (rows and columns ω_z, v_x, v_y) of the link's constant 6×6
spatial inertia (water included). Weight and buoyancy act along z and give no
in-plane moment, so they drop out (c = 0, as the derivation gives). Joint i
(``Rz(θ0_i + q_i) Tz(d_i) Tx(a_i)``) then maps a parent twist ``(ω, v)`` to
``(ω, Rᵀv + a ω ŷ)`` and has the motion axis ``(1, 0, a)``; a child wrench
adds ``(n + a f_y, R f)`` to its parent and ``τ_i = n + a f_y`` — the same
algebra as :mod:`symfish.compile.rnea` with its zero terms left out (about a
quarter fewer operations), equal to it to rounding.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from symfish.derive.chain import quarter_turns

__all__ = ["is_level_planar", "planar_tau"]

_PLANE = [2, 3, 4]  #: ω_z, v_x, v_y of a spatial vector (angular first)

DHRow = tuple[float, float, float, float]  #: (θ0, d, a, α): rad, m, m, rad


def is_level_planar(base: str, dh: Sequence[DHRow]) -> bool:
    """A planar base whose DH joints all turn about vertical axes (every α exactly 0)."""
    return base == "planar" and all(alpha == 0.0 or quarter_turns(alpha) == 0 for *_, alpha in dh)


def _force(M: np.ndarray, V: tuple, A: tuple) -> list:
    """``M A + V ×* M V`` in the plane for a spatial inertia ``M`` (6×6, diagonal linear block)."""
    P = M[np.ix_(_PLANE, _PLANE)]
    w, vx, vy = V
    f = [sum(P[r, c] * A[c] for c in range(3) if P[r, c] != 0.0) for r in range(3)]
    hx, hy = M[3, 3] * vx + M[3, 2] * w, M[4, 4] * vy + M[4, 2] * w  # in-plane linear momentum
    munk = vx * vy * (M[4, 4] - M[3, 3]) if M[4, 4] != M[3, 3] else 0.0
    n = munk + w * (vx * M[4, 2] - vy * M[3, 2])
    return [f[0] + n, f[1] - w * hy, f[2] + w * hx]


def planar_tau(dh: Sequence[DHRow], inertias: Sequence[np.ndarray], q: ca.SX, dq: ca.SX, ddq: ca.SX) -> ca.SX:
    """τ (N, N, N·m, then N·m per joint) of ``q = (x, y, ψ, q_1…q_n)``.

    ``inertias``: each link's 6×6 spatial inertia (``LinkBody.spatial_inertia``), the head first.
    """
    c, s = ca.cos(q[2]), ca.sin(q[2])
    V = (dq[2], c * dq[0] + s * dq[1], c * dq[1] - s * dq[0])
    A = (ddq[2], c * ddq[0] + s * ddq[1] + V[2] * dq[2], c * ddq[1] - s * ddq[0] - V[1] * dq[2])
    frames, forces = [], [_force(inertias[0], V, A)]
    for k, (theta0, _, a, _) in enumerate(dh):
        angle = q[3 + k] + theta0 if theta0 else q[3 + k]
        ck, sk, qd, qdd = ca.cos(angle), ca.sin(angle), dq[3 + k], ddq[3 + k]
        w = V[0] + qd
        vy0 = ck * V[2] - sk * V[1]
        V = (w, ck * V[1] + sk * V[2], vy0 + a * w if a else vy0)
        alpha = A[0] + qdd
        ay0 = ck * A[2] - sk * A[1]
        A = (alpha, ck * A[1] + sk * A[2] + qd * vy0, (ay0 + a * alpha if a else ay0) - qd * V[1])
        frames.append((ck, sk, a))
        forces.append(_force(inertias[k + 1], V, A))
    tau = [None] * len(dh)
    for k in range(len(dh) - 1, -1, -1):
        ck, sk, a = frames[k]
        n, fx, fy = forces[k + 1]
        tau[k] = n + a * fy if a else n
        pn, px, py = forces[k]
        forces[k] = [pn + tau[k], px + ck * fx - sk * fy, py + sk * fx + ck * fy]
    n, fx, fy = forces[0]
    return ca.vertcat(c * fx - s * fy, s * fx + c * fy, n, *tau)
