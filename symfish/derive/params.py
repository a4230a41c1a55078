"""The physical parameters of a chain, as numbers or as symbols.

Deriving with symbolic parameters gives the general expressions (the form a
paper prints, and the benchmark against sympy.physics.mechanics); deriving
with numbers bakes the model in and keeps the expressions small. Either way
:attr:`ChainParameters.values` maps every symbol to its number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import symengine as se

from symfish.model import FishModel

__all__ = ["BodyParameters", "ChainParameters", "chain_parameters", "added_mass"]


@dataclass(frozen=True)
class BodyParameters:
    """One link's inertial data in its own frame (SI).

    ``mass`` at ``com``; ``inertia`` (3×3) about the COM; the entrained water
    acts at ``centre`` with the diagonal added-mass ``added_mass`` (kg, along
    the frame's x, y, z) and ``added_inertia`` (kg·m², about x, y, z);
    ``weight`` is the net downward force (N) of gravity minus buoyancy.
    """

    mass: se.Basic
    com: se.DenseMatrix
    inertia: se.DenseMatrix
    centre: se.DenseMatrix
    added_mass: tuple[se.Basic, se.Basic, se.Basic]
    added_inertia: tuple[se.Basic, se.Basic, se.Basic]
    weight: se.Basic


@dataclass(frozen=True)
class ChainParameters:
    """DH rows (theta_offset, d, a, alpha) per joint and inertial data per link."""

    dh: tuple[tuple[se.Basic, se.Basic, se.Basic, se.Basic], ...]
    bodies: tuple[BodyParameters, ...]
    values: dict[se.Symbol, float] = field(default_factory=dict)


def added_mass(model: FishModel, link_index: int) -> tuple[float, float]:
    """Lateral added mass (kg) and added yaw inertia (kg·m²) of one link.

    Lighthill's slender-body value per unit length ``Cm · ¼ π ρ s²`` (SPEC §2)
    over the link length ℓ; the yaw inertia of that strip about the link's
    geometric centre is ``m_a ℓ² / 12``. There is no added mass along the axis.
    """
    link, water = model.links[link_index], model.water
    ma = water.added_mass_coefficient * 0.25 * math.pi * water.density_kg_m3 * link.span_m**2 * link.length_m
    return ma, ma * link.length_m**2 / 12.0


def chain_parameters(model: FishModel, symbolic: bool = False, water: bool = True) -> ChainParameters:
    """The model's parameters as exact numbers, or as named symbols when ``symbolic``.

    ``water=False`` drops the entrained-water added mass and buoyancy (the
    rigid chain, as Pinocchio or sympy.mechanics would model it).
    """
    values: dict[se.Symbol, float] = {}

    def par(name: str, value: float) -> se.Basic:
        if symbolic:
            s = se.Symbol(name)
            values[s] = float(value)
            return s
        return _exact(value)

    dh = tuple(
        (par(f"theta0_{i+1}", j.theta_offset_rad), par(f"d_{i+1}", j.d_m),
         par(f"a_{i+1}", j.a_m), par(f"alpha_{i+1}", j.alpha_rad))
        for i, j in enumerate(model.joints)
    )
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    bodies = []
    for i, link in enumerate(model.links):
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
        ma, ia = added_mass(model, i) if water else (0.0, 0.0)
        weight = g * (link.mass_kg - (rho * link.volume_m3 if water else 0.0))
        inertia = [[par(f"Ixx_{i}", ixx), par(f"Ixy_{i}", ixy), par(f"Ixz_{i}", ixz)],
                   [None, par(f"Iyy_{i}", iyy), par(f"Iyz_{i}", iyz)],
                   [None, None, par(f"Izz_{i}", izz)]]
        for r in range(3):
            for c in range(r):
                inertia[r][c] = inertia[c][r]
        mlat = par(f"ma_{i}", ma)
        ilat = par(f"Ia_{i}", ia)
        bodies.append(BodyParameters(
            mass=par(f"m_{i}", link.mass_kg),
            com=se.DenseMatrix(3, 1, [par(f"c{ax}_{i}", v) for ax, v in zip("xyz", link.com_m, strict=True)]),
            inertia=se.DenseMatrix(inertia),
            centre=se.DenseMatrix(3, 1, [par(f"g{ax}_{i}", v) for ax, v in zip("xyz", link.centre_m, strict=True)]),
            added_mass=(se.Integer(0), mlat, mlat),
            added_inertia=(se.Integer(0), ilat, ilat),
            weight=par(f"w_{i}", weight),
        ))
    return ChainParameters(dh, tuple(bodies), values)


def _exact(value: float) -> se.Basic:
    """Zeros and small integers stay exact so that they vanish from expressions."""
    if float(value).is_integer() and abs(value) < 1e6:
        return se.Integer(int(value))
    return se.RealDouble(float(value))
