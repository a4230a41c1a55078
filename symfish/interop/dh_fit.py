"""Standard DH rows from joint axes (common normals), in the robot's root frame at q = 0.

Given joint i's axis as a point and a unit direction (``z_{i-1}``: the
direction the URDF gives, so symfish's ``q_i`` is the URDF joint angle):

* **frame 0** (the base frame symfish's base coordinates refer to): z along
  axis 1, origin at the foot of the root origin on axis 1, x the root's x axis
  made perpendicular to z (the root's y axis when x is along the axis). It is
  the root frame itself when axis 1 is the root's +z through its origin; in
  general it sits at a constant ``base_frame`` in the root link;
* **frame i** (1 ≤ i < n): z along axis i+1, x along the common normal of axes
  i and i+1, origin where that normal meets axis i+1. Ties, resolved so that
  a chain exported by symfish comes back with the same rows:

  - axes within 1e-9 rad of **parallel**: the normal through frame i-1's
    origin (``d_i = 0``); **collinear** axes: ``x_i = x_{i-1}``, ``a_i = d_i = 0``;
  - **intersecting** axes (normal shorter than 1e-12 m): ``x_i = z_{i-1} × z_i``;
  - the **sign** of x_i is the one closer to ``x_{i-1}`` (so ``|θ0_i| ≤ π/2``
    and ``a_i`` may be negative — the fish convention, links extending
    backwards); when x_i ⟂ x_{i-1} it points from axis i to axis i+1;
* **frame n** (the last link; no next axis): ``d = a = 0``; ``θ0`` turns x_n
  onto the x axis of the ``last_axes`` hint made perpendicular to axis n, and
  ``α`` turns z_n towards the hint's z axis (the importer passes the last
  link's box axes, so a symfish export comes back with its own last row's
  angles); without a hint, or with its x along the axis, ``θ0 = α = 0``.

``θ0_i`` is the angle from x_{i-1} to x_i about z_{i-1}, ``d_i`` and ``a_i``
the offsets along z_{i-1} and x_i, ``α_i`` the angle from z_{i-1} to z_i
about x_i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symfish.interop.frames import Pose, rot_x, rot_z

__all__ = ["DhRow", "fit_dh", "dh_frames", "PARALLEL_RAD", "INTERSECT_M"]

#: Axes whose directions differ by less than this (rad) are treated as parallel.
PARALLEL_RAD = 1e-9
#: Axes closer than this (m) are treated as intersecting (or collinear when parallel).
INTERSECT_M = 1e-12


@dataclass(frozen=True)
class DhRow:
    """One standard DH row: θ0 (rad), d (m), a (m), α (rad)."""

    theta_offset_rad: float
    d_m: float
    a_m: float
    alpha_rad: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _frame0(point: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    origin = point - float(point @ z) * z  # foot of the root origin on axis 1
    for guess in np.eye(3)[:2]:
        x = guess - float(guess @ z) * z
        if np.linalg.norm(x) > 1e-6:
            return origin, _unit(x)
    raise AssertionError("unreachable: x and y cannot both be along z")


def _next_frame(
    o: np.ndarray, z: np.ndarray, x_prev: np.ndarray, p: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Origin and x axis of frame i from axis i (o, z) and axis i+1 (p, u)."""
    w = np.cross(z, u)
    r = p - o
    if np.linalg.norm(w) > PARALLEL_RAD:
        b = float(z @ u)
        s = (float(r @ z) - b * float(r @ u)) / (1.0 - b * b)
        t = (b * float(r @ z) - float(r @ u)) / (1.0 - b * b)
        foot_i, foot_next = o + s * z, p + t * u
        normal = foot_next - foot_i
        x = _unit(normal) if np.linalg.norm(normal) > INTERSECT_M else _unit(w)
    else:
        normal = r - float(r @ z) * z
        if np.linalg.norm(normal) <= INTERSECT_M:
            return o.copy(), x_prev.copy()
        foot_next, x = o + normal, _unit(normal)
    if float(x @ x_prev) < -1e-9:
        x = -x
    return foot_next, x


def _row(o0: np.ndarray, x0: np.ndarray, z0: np.ndarray, o1: np.ndarray, x1: np.ndarray, z1: np.ndarray) -> DhRow:
    r = o1 - o0
    return DhRow(
        math.atan2(float(np.cross(x0, x1) @ z0), float(x0 @ x1)),
        float(r @ z0),
        float(r @ x1),
        math.atan2(float(np.cross(z0, z1) @ x1), float(z0 @ z1)),
    )


def fit_dh(
    points: list[np.ndarray], axes: list[np.ndarray], last_axes: np.ndarray | None = None
) -> tuple[Pose, list[DhRow]]:
    """Frame 0 in the root frame and the n DH rows for joint axes (point, unit direction)."""
    z = _unit(np.asarray(axes[0], dtype=float))
    o, x = _frame0(np.asarray(points[0], dtype=float), z)
    frame0 = Pose(np.column_stack([x, np.cross(z, x), z]), o)
    rows = []
    for p, u in zip(points[1:], axes[1:], strict=True):
        u = _unit(np.asarray(u, dtype=float))
        o_next, x_next = _next_frame(o, z, x, np.asarray(p, dtype=float), u)
        rows.append(_row(o, x, z, o_next, x_next, u))
        o, x, z = o_next, x_next, u
    rows.append(_last_row(x, z, last_axes))
    return frame0, rows


def _last_row(x: np.ndarray, z: np.ndarray, hint: np.ndarray | None) -> DhRow:
    """Row n: θ0 and α from the hint's x and z axes (columns), d = a = 0."""
    if hint is None:
        return DhRow(0.0, 0.0, 0.0, 0.0)
    hx = hint[:, 0] - float(hint[:, 0] @ z) * z
    if np.linalg.norm(hx) <= 1e-6:
        return DhRow(0.0, 0.0, 0.0, 0.0)
    theta = math.atan2(float(np.cross(x, hx) @ z), float(x @ hx))
    xn = _unit(hx)
    hz = hint[:, 2] - float(hint[:, 2] @ xn) * xn
    alpha = math.atan2(float(np.cross(z, hz) @ xn), float(z @ hz)) if np.linalg.norm(hz) > 1e-6 else 0.0
    return DhRow(theta, 0.0, 0.0, alpha)


def dh_frames(frame0: Pose, rows: list[DhRow]) -> list[Pose]:
    """DH frames 0…n at q = 0 as the rows compose them (what symfish computes), root frame."""
    frames = [frame0]
    for row in rows:
        step = Pose(rot_z(row.theta_offset_rad), np.zeros(3)) @ Pose(
            rot_x(row.alpha_rad), np.array([row.a_m, 0.0, row.d_m])
        )
        frames.append(frames[-1] @ step)
    return frames
