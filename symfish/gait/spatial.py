"""The fish chain in 3-D: yaw and pitch joints from the DH rows, and its forward kinematics.

Frames
------
Head frame = DH frame 0 (x forward, y to the left, z up); joint ``i``
(1-based) is the origin of frame ``i − 1`` and the standard DH row places
frame ``i``: ``T_i = Rz(θ0_i + q_i) Tz(d_i) Tx(a_i) Rx(α_i)``, so the next
joint (or the tail tip after the last row) is at ``P_{i+1} = P_i + R_{i−1}
Rz(θ0_i + q_i) (a_i, 0, d_i)``. The wave frame of :mod:`symfish.gait.chain`
is the head frame turned by π about z with its origin at the nose:
``x = ℓ_head − X``, ``y = −Y``, ``z = Z`` (x tailward, y to the fish's
right, z up), so a midline point ``(s, h_y(s), h_z(s))`` is the head-frame
point ``(ℓ_head − s, −h_y, h_z)``.

Units
-----
A joint bends the body about its own axis only, so in 3-D one joint cannot
put the point behind it on a space curve. :func:`spatial_chain` groups the
joints into *units*: two successive joints whose axes differ (a yaw joint
and a pitch joint, as in a universal joint with a bracket between, e.g.
``paper_fish_3d``) form a 2-DOF unit whose far end — the end of its second
segment — can be put on the midline; any other joint is a 1-DOF unit whose
end is put on the midline within the joint's bending plane. The fit points
are the units' ends: a square problem, so the unconstrained fit meets the
midline exactly there (a bracket's far end is, in general, a little off it).
A planar yaw chain is all 1-DOF units: its fit is the planar one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca

from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel

__all__ = [
    "SpatialChain",
    "spatial_chain",
    "is_planar_model",
    "forward_points",
    "points_function",
    "head_to_wave",
]


@dataclass(frozen=True)
class SpatialChain:
    """The 3-D chain of a model (m, rad): DH rows, joint kinds, limits and units.

    ``kinds``: "yaw" or "pitch" per joint (:meth:`FishModel.joint_kinds`);
    ``units``: tuples of joint indices (0-based) fitted together, see the
    module docstring; ``max_speed_rad_s``: servo no-load speeds.
    """

    joint_names: tuple[str, ...]
    head_length_m: float
    a_m: tuple[float, ...]
    d_m: tuple[float, ...]
    theta_offset_rad: tuple[float, ...]
    alpha_rad: tuple[float, ...]
    kinds: tuple[str, ...]
    angle_min_rad: tuple[float, ...]
    angle_max_rad: tuple[float, ...]
    max_speed_rad_s: tuple[float, ...]
    units: tuple[tuple[int, ...], ...]

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def lengths_m(self) -> tuple[float, ...]:
        """Segment lengths ``−a_i`` (m)."""
        return tuple(-a for a in self.a_m)

    @property
    def length_m(self) -> float:
        """Nose to tail tip along the straight chain (m)."""
        return self.head_length_m + sum(self.lengths_m)

    def pitch_joints(self) -> tuple[int, ...]:
        """Indices of the pitch joints."""
        return tuple(i for i, k in enumerate(self.kinds) if k == "pitch")


def is_planar_model(model: FishModel) -> bool:
    """True when every joint is a yaw joint with α = 0 (the planar chain of :mod:`~symfish.gait.chain`)."""
    return all(abs(math.remainder(j.alpha_rad, 2 * math.pi)) <= 1e-12 for j in model.joints)


def _units(kinds: tuple[str, ...]) -> tuple[tuple[int, ...], ...]:
    units, i = [], 0
    while i < len(kinds):
        if i + 1 < len(kinds) and kinds[i] != kinds[i + 1]:
            units.append((i, i + 1))
            i += 2
        else:
            units.append((i,))
            i += 1
    return tuple(units)


def spatial_chain(model: FishModel) -> SpatialChain:
    """The 3-D chain of ``model``; GaitError lists every joint that is neither yaw nor pitch."""
    kinds = model.joint_kinds()
    problems = []
    for i, (j, (kind, _)) in enumerate(zip(model.joints, kinds, strict=True)):
        if kind == "other":
            problems.append(
                BadValue(
                    f"joints[{i}] ({j.name})", "axis neither z0 nor y0", "a yaw or pitch joint in the straight body"
                )
            )
        if not j.a_m < 0:
            problems.append(BadValue(f"joints[{i}].a_m", j.a_m, "< 0: links must extend tailward from their joint"))
    if problems:
        raise GaitError(f"model {model.name!r} is not a tailward yaw/pitch chain", problems)
    js = model.joints
    kind_names = tuple(k for k, _ in kinds)
    return SpatialChain(
        joint_names=tuple(j.name for j in js),
        head_length_m=model.links[0].length_m,
        a_m=tuple(j.a_m for j in js),
        d_m=tuple(j.d_m for j in js),
        theta_offset_rad=tuple(j.theta_offset_rad for j in js),
        alpha_rad=tuple(j.alpha_rad for j in js),
        kinds=kind_names,
        angle_min_rad=tuple(j.angle_min_rad for j in js),
        angle_max_rad=tuple(j.angle_max_rad for j in js),
        max_speed_rad_s=tuple(j.servo.no_load_speed_rad_s for j in js),
        units=_units(kind_names),
    )


def _clean(v: float) -> float:
    """cos/sin of a DH angle with the rounding of ±π/2 removed (exact 0 and ±1)."""
    return 0.0 if abs(v) < 1e-12 else (math.copysign(1.0, v) if abs(abs(v) - 1) < 1e-12 else v)


def rot_z(angle: Any) -> ca.SX:
    """Rotation about z by ``angle`` (rad), SX."""
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def rot_x(alpha: float) -> ca.DM:
    """Rotation about x by a constant ``alpha`` (rad), exact for multiples of π/2."""
    c, s = _clean(math.cos(alpha)), _clean(math.sin(alpha))
    return ca.DM([[1, 0, 0], [0, c, -s], [0, s, c]])


def joint_step(chain: SpatialChain, i: int, q_i: Any, P: Any, R: Any) -> tuple[Any, Any]:
    """Joint ``i``: the next joint's head-frame position and frame ``i``'s orientation."""
    A = R @ rot_z(chain.theta_offset_rad[i] + q_i)
    return P + A @ ca.DM([chain.a_m[i], 0.0, chain.d_m[i]]), A @ rot_x(chain.alpha_rad[i])


def forward_points(chain: SpatialChain, q: Any, stations: int = 0) -> ca.SX:
    """Wave-frame points (3 × m, m) for joint angles ``q`` (SX column of n).

    Columns: the next joint / tail tip of each segment (n), then ``stations``
    evenly spaced interior points of each segment (on its chord).
    """
    P, R = ca.SX.zeros(3), ca.SX.eye(3)
    ends, mids = [], []
    fractions = [(s + 1) / (stations + 1) for s in range(stations)]
    for i in range(chain.n_joints):
        P_next, R = joint_step(chain, i, q[i], P, R)
        mids += [P + f * (P_next - P) for f in fractions]
        ends.append(P_next)
        P = P_next
    return head_to_wave(chain, ca.horzcat(*ends, *mids))


def head_to_wave(chain: SpatialChain, P: Any) -> Any:
    """Head-frame points (3 × m) → wave frame: ``(ℓ_head − X, −Y, Z)``."""
    return ca.vertcat(chain.head_length_m - P[0, :], -P[1, :], P[2, :])


def points_function(chain: SpatialChain, stations: int = 0) -> ca.Function:
    """Function "chain_points3d" ``q → P``: the wave-frame points (3 × m, m) of :func:`forward_points`."""
    q = ca.SX.sym("q", chain.n_joints)
    return ca.Function("chain_points3d", [q], [forward_points(chain, q, stations)], ["q"], ["P"])
