"""A chain's parameters as data: each body's inertial and water parameters (:class:`BodyParameters`,
:class:`EntrainedWater`), the whole chain's (:class:`ChainParameters`), and :func:`quarter_turns`
(DH angles that are exact multiples of π/2); :mod:`symfish.derive.params` fills them from a model."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import symengine as se

__all__ = ["BodyParameters", "EntrainedWater", "ChainParameters", "quarter_turns"]


@dataclass(frozen=True)
class BodyParameters:
    """One link's inertial data in its own frame (SI).

    ``mass`` at ``com``; ``inertia`` (3×3) about the COM; the entrained water
    acts at ``centre`` with the diagonal added-mass ``added_mass`` (kg, along
    the frame's x, y, z) and ``added_inertia`` (kg·m², about x, y, z);
    ``weight`` is the net downward force (N) of gravity minus buoyancy at the
    COM, and ``buoyancy`` (N, ``ρ g V``) with ``buoyancy_offset`` (m, frame
    i: centre of buoyancy minus COM) the couple of buoyancy acting at the
    centre of buoyancy rather than at the COM (zero offset: no couple).
    """

    mass: se.Basic
    com: se.DenseMatrix
    inertia: se.DenseMatrix
    centre: se.DenseMatrix
    added_mass: tuple[se.Basic, se.Basic, se.Basic]
    added_inertia: tuple[se.Basic, se.Basic, se.Basic]
    weight: se.Basic
    buoyancy: se.Basic = se.Integer(0)
    buoyancy_offset: se.DenseMatrix = field(default_factory=lambda: se.zeros(3, 1))


@dataclass(frozen=True)
class EntrainedWater:
    """A link's entrained water in its frame (SI): added mass along y and z (kg), added
    inertia about x (roll), y and z (kg·m²); ``round`` when the section is round."""

    mass_y: float
    mass_z: float
    inertia_x: float
    inertia_y: float
    inertia_z: float
    round: bool
    mass_x: float = 0.0  #: along the axis (surge): only the head of a model naming ``head_added_mass``


@dataclass(frozen=True)
class ChainParameters:
    """DH rows (theta_offset, d, a, alpha) per joint and inertial data per link."""

    dh: tuple[tuple[se.Basic, se.Basic, se.Basic, se.Basic], ...]
    bodies: tuple[BodyParameters, ...]
    values: dict[se.Symbol, float] = field(default_factory=dict)


def quarter_turns(angle_rad: float) -> int | None:
    """k when ``angle_rad`` is k·π/2 to within 1e-12 rad (|k| ≤ 8), else None."""
    k = round(angle_rad / (math.pi / 2))
    return k if abs(k) <= 8 and abs(angle_rad - k * math.pi / 2) <= 1e-12 else None
