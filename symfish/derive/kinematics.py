"""Standard Denavit–Hartenberg kinematics of an n-joint chain on a floating base.

Coordinates ``q = (base, joints)``:

* planar base: ``(x, y, psi)`` — position in the horizontal plane (m) and yaw
  (rad) of frame 0 (the head);
* 6-DOF base: ``(x, y, z, psi, theta, phi)`` — position (m) and Z-Y-X Euler
  angles yaw, pitch, roll (rad), ``R = Rz(psi) Ry(theta) Rx(phi)``. This
  parametrisation is singular at pitch ``theta = ±π/2`` (a fish swimming
  straight up), which is outside any swimming study; the planar case has no
  singularity.

Joint ``i`` (1-based) rotates frame ``i-1`` about its z axis, then the fixed
part of the DH row follows: ``T(i-1, i) = Rz(theta0_i + q_i) Tz(d_i) Tx(a_i)
Rx(alpha_i)``. Link ``i`` lives in frame ``i`` (the head in frame 0).

Jacobians map ``dq`` to: the world-frame velocity of each link's COM
(``Jv_com``) and, in the link's own frame, its angular velocity
(``Jw_body``, ``[ω]× = Rᵀ Ṙ``), the velocity of its COM (``Jv_com_body``) and
of its geometric centre (``Jv_centre``), where the entrained water acts.
"""

from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from symfish.derive.chain import ChainParameters

__all__ = ["Kinematics", "derive_kinematics", "coordinate_names", "rot_x", "rot_y", "rot_z", "homogeneous"]


def rot_z(a: se.Basic) -> se.DenseMatrix:
    """Rotation about z by angle ``a`` (rad)."""
    c, s = se.cos(a), se.sin(a)
    return se.DenseMatrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_y(a: se.Basic) -> se.DenseMatrix:
    """Rotation about y by angle ``a`` (rad)."""
    c, s = se.cos(a), se.sin(a)
    return se.DenseMatrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_x(a: se.Basic) -> se.DenseMatrix:
    """Rotation about x by angle ``a`` (rad)."""
    c, s = se.cos(a), se.sin(a)
    return se.DenseMatrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def homogeneous(rotation: se.DenseMatrix, translation: se.DenseMatrix) -> se.DenseMatrix:
    """4×4 homogeneous transform from a 3×3 rotation and a 3×1 translation."""
    rows = [[rotation[r, c] for c in range(3)] + [translation[r]] for r in range(3)]
    return se.DenseMatrix(rows + [[0, 0, 0, 1]])


def dh_transform(theta: se.Basic, d: se.Basic, a: se.Basic, alpha: se.Basic) -> se.DenseMatrix:
    """Standard DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``."""
    ct, st, ca, sa = se.cos(theta), se.sin(theta), se.cos(alpha), se.sin(alpha)
    return se.DenseMatrix(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def coordinate_names(base: str, n_joints: int) -> tuple[str, ...]:
    """Names of the generalised coordinates, base first."""
    head = ("x", "y", "psi") if base == "planar" else ("x", "y", "z", "psi", "theta", "phi")
    return head + tuple(f"q{i + 1}" for i in range(n_joints))


@dataclass(frozen=True)
class Kinematics:
    """Symbolic frames and Jacobians of a chain (SymEngine expressions).

    ``frames[i]`` is the world transform of frame ``i`` (4×4); ``com[i]`` and
    ``centre[i]`` are world positions (3×1, m); the Jacobians are 3×nq.
    """

    names: tuple[str, ...]
    q: tuple[se.Symbol, ...]
    dq: tuple[se.Symbol, ...]
    frames: tuple[se.DenseMatrix, ...]
    com: tuple[se.DenseMatrix, ...]
    centre: tuple[se.DenseMatrix, ...]
    Jv_com: tuple[se.DenseMatrix, ...]
    Jw_body: tuple[se.DenseMatrix, ...]
    Jv_centre: tuple[se.DenseMatrix, ...]
    Jv_com_body: tuple[se.DenseMatrix, ...]

    @property
    def n_q(self) -> int:
        """Number of generalised coordinates."""
        return len(self.q)


def _base_transform(base: str, q: tuple[se.Symbol, ...]) -> se.DenseMatrix:
    if base == "planar":
        x, y, psi = q[:3]
        return homogeneous(rot_z(psi), se.DenseMatrix([x, y, 0]))
    x, y, z, psi, theta, phi = q[:6]
    return homogeneous(rot_z(psi) * rot_y(theta) * rot_x(phi), se.DenseMatrix([x, y, z]))


def _cross(a: se.DenseMatrix, b: se.DenseMatrix) -> se.DenseMatrix:
    return se.DenseMatrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _base_twist(
    base: str, q: tuple[se.Symbol, ...], dq: tuple[se.Symbol, ...]
) -> tuple[se.DenseMatrix, se.DenseMatrix]:
    """Body-frame linear and angular velocity of frame 0, linear in ``dq``."""
    if base == "planar":
        R = rot_z(q[2])
        return R.T * se.DenseMatrix([dq[0], dq[1], 0]), se.DenseMatrix([0, 0, dq[2]])
    psi, theta, phi = q[3:6]
    R = rot_z(psi) * rot_y(theta) * rot_x(phi)
    rx, ry = rot_x(phi), rot_y(theta)
    w = (
        rx.T * ry.T * se.DenseMatrix([0, 0, dq[3]])
        + rx.T * se.DenseMatrix([0, dq[4], 0])
        + se.DenseMatrix([dq[5], 0, 0])
    )
    return R.T * se.DenseMatrix(list(dq[:3])), w


def derive_kinematics(base: str, params: ChainParameters) -> Kinematics:
    """Frames, COM/centre positions and Jacobians for ``base`` and ``params``.

    Body-frame velocities are propagated link by link (as in recursive
    Newton–Euler), which keeps them free of ``cos² + sin²`` terms that a
    symbolic ``Rᵀ Ṙ`` would leave unsimplified.
    """
    n = len(params.dh)
    names = coordinate_names(base, n)
    q = tuple(se.Symbol(name) for name in names)
    dq = tuple(se.Symbol("d" + name) for name in names)
    nb = len(names) - n
    frames = [_base_transform(base, q)]
    v, w = _base_twist(base, q, dq)
    twists = [(v, w)]
    zhat = se.DenseMatrix([0, 0, 1])
    for i, (theta0, d, a, alpha) in enumerate(params.dh):
        theta = theta0 + q[nb + i]
        frames.append(frames[-1] * dh_transform(theta, d, a, alpha))
        rz, rx = rot_z(theta), rot_x(alpha)
        w_mid = rz.T * (w + zhat * dq[nb + i])
        v_mid = rz.T * v + _cross(w_mid, se.DenseMatrix([a, 0, d]))
        v, w = rx.T * v_mid, rx.T * w_mid
        twists.append((v, w))
    qvec, dqvec = se.DenseMatrix(list(q)), se.DenseMatrix(list(dq))
    com, centre, jv_com, jw_body, jv_centre, jv_com_body = [], [], [], [], [], []
    for T, body, (v, w) in zip(frames, params.bodies, twists, strict=True):
        R, origin = T[:3, :3], T[:3, 3]
        p_com = origin + R * body.com
        com.append(p_com)
        centre.append(origin + R * body.centre)
        jv_com.append(p_com.jacobian(qvec))
        jw_body.append(w.jacobian(dqvec))
        jv_centre.append((v + _cross(w, body.centre)).jacobian(dqvec))
        jv_com_body.append((v + _cross(w, body.com)).jacobian(dqvec))
    return Kinematics(
        names,
        q,
        dq,
        tuple(frames),
        tuple(com),
        tuple(centre),
        tuple(jv_com),
        tuple(jw_body),
        tuple(jv_centre),
        tuple(jv_com_body),
    )
