"""The fish chain as a planar polyline in the wave frame: what the IK fits.

Wave frame
----------
The body wave ``h(x, t)`` lives in a frame whose x axis runs from the nose
(x = 0) to the tail along the body axis and whose y axis is the lateral
displacement. symfish takes it to be the **head frame** (DH frame 0) turned by
π about z, with its origin at the nose: ``x = ℓ_head − X``, ``y = −Y``
(``X, Y`` in frame 0, X forward). The head is the reference: it is held on the
body axis (base pose 0) while the joints bend the chain onto the midline, so a
joint angle is the difference of the absolute angles of successive segments,
positive counter-clockwise seen from above (z up), as in the DH model.

Geometry
--------
The nose is at head-frame ``X = links[0].length_m`` (the head extends forward
from joint 1 by its length, as in the bundled models); joint 1 is the frame-0
origin, so in the wave frame it sits at ``(ℓ_head, 0)``. Joint ``i`` (1-based)
turns segment ``i`` of length ``ℓ_i = −a_i`` (links extend tailward, ``a_i <
0``) to the absolute angle ``φ_i = Σ_{k≤i} (θ0_k + q_k)``; the next joint
(or the tail tip, after the last link) is at ``p_{i+1} = p_i + ℓ_i (cos φ_i,
sin φ_i)``. Joints must be yaw joints (``α_i = 0``): the IK is planar.

Where the head is (``head``)
----------------------------
* ``"axis"`` (default): the head frame is the wave frame itself: the head
  lies on the body axis from the nose ``(0, 0)`` to joint 1 at ``(ℓ_head, 0)``
  whatever the midline does there (for waves with ``h ≠ 0`` near the head
  this shows up in the residual).
* ``"chord"``: the head lies on the midline's chord from the nose
  ``(0, h(0, t))`` to the midline point at distance ``ℓ_head`` (joint 1), and
  the chain is expressed in that head frame: the midline is moved rigidly so
  that the head is on the axis. Joint angles are then relative to the head
  and invariant to rigid motions of the midline (the head's sway and yaw
  are what a free fish's head does, "recoil").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel

__all__ = ["PlanarChain", "planar_chain", "chain_points", "HEADS", "check_head"]


@dataclass(frozen=True)
class PlanarChain:
    """The planar yaw chain of a model (m, rad).

    ``head_length_m``: nose to joint 1; ``lengths_m``: segment ``i`` from joint
    ``i`` to the next joint or the tail tip; ``theta_offset_rad``: constant DH
    offsets; ``angle_min_rad``/``angle_max_rad``: joint limits;
    ``max_speed_rad_s``: servo no-load speeds.
    """

    joint_names: tuple[str, ...]
    head_length_m: float
    lengths_m: tuple[float, ...]
    theta_offset_rad: tuple[float, ...]
    angle_min_rad: tuple[float, ...]
    angle_max_rad: tuple[float, ...]
    max_speed_rad_s: tuple[float, ...]

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def length_m(self) -> float:
        """Nose to tail tip along the straight chain (m)."""
        return self.head_length_m + sum(self.lengths_m)


def planar_chain(model: FishModel) -> PlanarChain:
    """Extract the planar chain of ``model``; GaitError lists every non-planar row."""
    problems = []
    for i, j in enumerate(model.joints):
        if abs(math.remainder(j.alpha_rad, 2 * math.pi)) > 1e-12:
            problems.append(
                BadValue(f"joints[{i}].alpha_rad", j.alpha_rad, "0: the gait IK handles planar yaw chains only")
            )
        if not j.a_m < 0:
            problems.append(BadValue(f"joints[{i}].a_m", j.a_m, "< 0: links must extend tailward from their joint"))
    if problems:
        raise GaitError(f"model {model.name!r} is not a planar tailward yaw chain", problems)
    js = model.joints
    return PlanarChain(
        joint_names=tuple(j.name for j in js),
        head_length_m=model.links[0].length_m,
        lengths_m=tuple(-j.a_m for j in js),
        theta_offset_rad=tuple(j.theta_offset_rad for j in js),
        angle_min_rad=tuple(j.angle_min_rad for j in js),
        angle_max_rad=tuple(j.angle_max_rad for j in js),
        max_speed_rad_s=tuple(j.servo.no_load_speed_rad_s for j in js),
    )


HEADS = ("axis", "chord")


def check_head(head: str) -> None:
    """GaitError unless ``head`` is one of :data:`HEADS`."""
    if head not in HEADS:
        raise GaitError("unknown head reference", [BadValue("head", head, f"one of {HEADS}")])


def chain_points(
    chain: PlanarChain, q: Any, stations: int = 0, include_fixed: bool = False, pose: tuple[Any, Any] | None = None
) -> tuple[Any, Any]:
    """Wave-frame coordinates ``(x, y)`` (m) of the fit points for joint angles ``q``.

    ``q``: NumPy array ``(..., n)`` (rad) or a CasADi SX/MX column of n.
    Order: the next joint / tail tip of each segment (n points), then
    ``stations`` evenly spaced interior points of each segment. With
    ``include_fixed`` the points fixed with the head (nose, joint 1 and
    ``stations`` interior points of the head) come first. ``pose = (y0, φ0)``
    places the head frame with its nose at ``(0, y0)`` turned by ``φ0`` (rad;
    arrays broadcast over the leading axes of ``q``), as for ``head="chord"``.
    """
    symbolic = isinstance(q, (ca.SX, ca.MX))
    cos, sin = (ca.cos, ca.sin) if symbolic else (np.cos, np.sin)
    col = (lambda k: q[k]) if symbolic else (lambda k: np.asarray(q, dtype=float)[..., k])
    zero = 0.0 if symbolic else np.zeros(np.shape(q)[:-1])
    x, y, phi = chain.head_length_m + zero, zero, 0.0
    ends_x, ends_y, mid_x, mid_y = [], [], [], []
    fractions = [(s + 1) / (stations + 1) for s in range(stations)]
    for i, length in enumerate(chain.lengths_m):
        phi = phi + chain.theta_offset_rad[i] + col(i)
        c, s = cos(phi), sin(phi)
        mid_x += [x + f * length * c for f in fractions]
        mid_y += [y + f * length * s for f in fractions]
        x, y = x + length * c, y + length * s
        ends_x.append(x)
        ends_y.append(y)
    xs, ys = ends_x + mid_x, ends_y + mid_y
    if include_fixed:
        head = [0.0] + [f * chain.head_length_m for f in fractions] + [chain.head_length_m]
        xs, ys = [h + zero for h in head] + xs, [zero for _ in head] + ys
    if symbolic:
        X, Y = ca.vertcat(*xs), ca.vertcat(*ys)
    else:
        X, Y = np.stack(xs, axis=-1), np.stack(ys, axis=-1)
    if pose is None:
        return X, Y
    y0, phi0 = pose
    if not symbolic:
        y0, phi0 = np.asarray(y0)[..., None], np.asarray(phi0)[..., None]
    c0, s0 = cos(phi0), sin(phi0)
    return c0 * X - s0 * Y, y0 + s0 * X + c0 * Y
