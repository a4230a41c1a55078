"""The chain's fixed transforms in the joint-frame convention of URDF and MJCF.

symfish's frames are standard DH (SPEC §1): ``T(i-1, i) = Rz(θ0_i + q_i) · F_i``
with the fixed part ``F_i = Tz(d_i) · Tx(a_i) · Rx(α_i)``; link i's COM,
inertia and geometric centre are given in DH frame i (after the whole row).
URDF and MJCF instead give each link the frame of the joint that moves it,
``J_i = frame_{i-1} · Rz(θ0_i + q_i)``, with the joint's axis its z axis. So:

* body 0 (the head) has DH frame 0 itself;
* body i sits in body i-1 at ``F_{i-1} · Rz(θ0_i)`` (``F_0`` = identity), its
  joint turns about its own z axis;
* link i's data map from DH frame i into ``J_i`` through ``F_i``: the COM and
  the geometric centre as points, the inertia as a frame rotated by ``Rx(α_i)``.

Floats are written with ``repr`` (shortest exact round trip), so a file read
back gives the same doubles; ``-0.0`` is written ``0.0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symfish.model.fish import FishModel, Joint, Link

__all__ = [
    "Pose",
    "rot_x",
    "rot_y",
    "rot_z",
    "dh_fixed",
    "joint_placements",
    "link_offsets",
    "inertia_matrix",
    "box_size",
    "rpy_of",
    "rpy_matrix",
    "quat_of",
    "num",
    "nums",
    "MIN_BOX_M",
]

#: Smallest box edge written (m): a zero span or volume is drawn this thin.
MIN_BOX_M = 1e-3


@dataclass(frozen=True)
class Pose:
    """A rigid transform: rotation ``R`` (3×3) and translation ``p`` (m)."""

    R: np.ndarray
    p: np.ndarray

    @staticmethod
    def identity() -> Pose:
        """The identity transform."""
        return Pose(np.eye(3), np.zeros(3))

    def __matmul__(self, other: Pose) -> Pose:
        return Pose(self.R @ other.R, self.R @ other.p + self.p)

    def point(self, x) -> np.ndarray:
        """A point given in the child frame, in the parent frame (m)."""
        return self.R @ np.asarray(x, dtype=float) + self.p

    def inverse(self) -> Pose:
        """The inverse transform."""
        return Pose(self.R.T, -self.R.T @ self.p)


def rot_x(a: float) -> np.ndarray:
    """Rotation about x by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation about y by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation about z by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def dh_fixed(joint: Joint) -> Pose:
    """``F = Tz(d) · Tx(a) · Rx(α)`` of a DH row."""
    return Pose(rot_x(joint.alpha_rad), np.array([joint.a_m, 0.0, joint.d_m]))


def joint_placements(model: FishModel) -> list[Pose]:
    """Per joint i (1…n): body i's frame in body i-1's frame at q = 0, ``F_{i-1} · Rz(θ0_i)``."""
    out, previous = [], Pose.identity()
    for joint in model.joints:
        out.append(previous @ Pose(rot_z(joint.theta_offset_rad), np.zeros(3)))
        previous = dh_fixed(joint)
    return out


def link_offsets(model: FishModel) -> list[Pose]:
    """Per link i (0…n): DH frame i in body i's joint frame (identity for the head, else ``F_i``)."""
    return [Pose.identity()] + [dh_fixed(j) for j in model.joints]


def inertia_matrix(link: Link) -> np.ndarray:
    """The 3×3 inertia about the COM (kg·m²) from the six components ``Ixx Iyy Izz Ixy Ixz Iyz``."""
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def box_size(link: Link) -> tuple[float, float, float]:
    """Display/contact box edges (m): length along x, width along y, span along z of DH frame i.

    The width and span are the section's two extents (:attr:`~symfish.model.Link.section_m`);
    any edge below :data:`MIN_BOX_M` is drawn that thin.
    """
    width, span = link.section_m
    return (max(link.length_m, MIN_BOX_M), max(width, MIN_BOX_M), max(span, MIN_BOX_M))


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw (rad) → ``Rz(yaw) · Ry(pitch) · Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw (rad) of a rotation matrix (``R = Rz(y) Ry(p) Rx(r)``)."""
    cos_pitch = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cos_pitch)
    if cos_pitch < 1e-12:  # gimbal lock: put the whole turn into yaw
        return 0.0, pitch, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def quat_of(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix, ``w ≥ 0`` (MuJoCo's order)."""
    w2 = 1.0 + R[0, 0] + R[1, 1] + R[2, 2]
    candidates = (
        w2,
        1.0 + R[0, 0] - R[1, 1] - R[2, 2],
        1.0 - R[0, 0] + R[1, 1] - R[2, 2],
        1.0 - R[0, 0] - R[1, 1] + R[2, 2],
    )
    k = int(np.argmax(candidates))
    s = 2.0 * math.sqrt(candidates[k])
    if k == 0:
        q = (s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    elif k == 1:
        q = ((R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s)
    elif k == 2:
        q = ((R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s)
    else:
        q = ((R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4)
    sign = -1.0 if q[0] < 0 else 1.0
    return tuple(sign * float(v) for v in q)  # type: ignore[return-value]


def num(x: float) -> str:
    """A float as the shortest text that reads back to the same double; ``-0.0`` → ``0.0``."""
    return repr(float(x) + 0.0)


def nums(values) -> str:
    """Space-separated :func:`num` of each value."""
    return " ".join(num(v) for v in values)
