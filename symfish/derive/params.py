"""The physical parameters of a chain, as numbers or as symbols.

Deriving with symbolic parameters gives the general expressions (the form a
paper prints, and the benchmark against sympy.physics.mechanics); deriving
with numbers bakes the model in and keeps the expressions small. Either way
:attr:`ChainParameters.values` maps every symbol to its number.
"""

from __future__ import annotations

import dataclasses
import math
import sys

import symengine as se

from symfish.derive.chain import BodyParameters, ChainParameters, EntrainedWater, quarter_turns
from symfish.model.fish import FishModel
from symfish.water.lamb import fin_reduction, head_water

__all__ = ["chain_parameters", "added_mass", "entrained_water", "net_weight", "NEUTRAL_RTOL"]

#: a link is neutrally buoyant when its mass and displaced water (ρV, kg) differ by at most this
#: fraction of the larger: the difference is then rounding (0.07 kg against 1000 kg/m³ × 7e-5 m³
#: differ by 1.4e-17 kg), and its net weight is exactly 0, so no weight term of that link is left
#: in c or in a pass (as a DH angle at a multiple of π/2 is exact)
NEUTRAL_RTOL = 8 * sys.float_info.epsilon


def entrained_water(model: FishModel, link_index: int) -> EntrainedWater:
    """Added mass and added inertia of one link's entrained water, in its frame.

    Strip theory over the link's wetted length ℓ (``Link.wetted_m``, centred on
    ``centre_m``) with Lighthill's slender-body value per unit length (SPEC §2),
    the section's extents ``(s_y, s_z) = Link.section_m`` (along the frame's y
    and z):

    * motion along y pushes the extent along z: ``m_y = Cm ¼ π ρ s_z² ℓ``;
      along z, the extent along y: ``m_z = Cm ¼ π ρ s_y² ℓ``; none along x;
    * rotation about z moves the strip along y: ``I_z = m_y ℓ²/12`` (about
      the geometric centre), about y: ``I_y = m_z ℓ²/12``;
    * roll (about x) of an elliptic section with half-extents a, b:
      ``I_x = Cm π ρ (a² − b²)² / 8 · ℓ`` (zero for a round one).

    The head (link 0) of a model whose ``[water] terms`` name ``head_added_mass``
    instead has Lamb's finite-length values, with surge, independent of Cm
    (:func:`symfish.water.lamb.head_water`); with ``fin_added_mass`` the last
    link's lateral values are a plate's (:func:`symfish.water.lamb.fin_reduction`, times Cm).
    """
    link, water = model.links[link_index], model.water
    if link_index == 0 and "head_added_mass" in water.terms:
        return _head_water(model)
    if link_index == len(model.links) - 1 and "fin_added_mass" in water.terms:
        return _fin_water(model)
    k = water.added_mass_coefficient * 0.25 * math.pi * water.density_kg_m3
    sy, sz = link.section_m
    my = k * link.span_m**2 * link.wetted_m  # evaluated in the planar derivation's order, bit for bit
    if sy == sz:
        iz = my * link.wetted_m**2 / 12.0
        return EntrainedWater(my, my, 0.0, iz, iz, True)
    mz = k * sy**2 * link.wetted_m
    a2, b2 = (sy / 2) ** 2, (sz / 2) ** 2
    ix = water.added_mass_coefficient * math.pi * water.density_kg_m3 * (a2 - b2) ** 2 / 8.0 * link.wetted_m
    return EntrainedWater(my, mz, ix, mz * link.wetted_m**2 / 12.0, my * link.wetted_m**2 / 12.0, False)


def net_weight(model: FishModel, link_index: int, water: bool = True) -> float:
    """A link's weight less its buoyancy (N, along world −z): ``g (m − ρV)``, exactly 0 for a
    neutrally buoyant link (:data:`NEUTRAL_RTOL`); ``water=False``: ``g m``."""
    link, g = model.links[link_index], model.water.gravity_m_s2
    if not water:
        return g * link.mass_kg
    displaced = model.water.density_kg_m3 * link.volume_m3
    if abs(link.mass_kg - displaced) <= NEUTRAL_RTOL * max(link.mass_kg, displaced):
        return 0.0
    return g * (link.mass_kg - displaced)


def _head_water(model: FishModel) -> EntrainedWater:
    link, water = model.links[0], model.water
    h = head_water(link.wetted_m, link.section_m, link.volume_m3, water.density_kg_m3)
    sy, sz = link.section_m
    a2, b2 = (sy / 2) ** 2, (sz / 2) ** 2
    ix = water.added_mass_coefficient * math.pi * water.density_kg_m3 * (a2 - b2) ** 2 / 8.0 * link.wetted_m
    return EntrainedWater(h.mass_y, h.mass_z, ix, h.inertia_y, h.inertia_z, sy == sz, h.mass_x)


def _fin_water(model: FishModel) -> EntrainedWater:
    link, water = model.links[-1], model.water
    plain = dataclasses.replace(model, water=dataclasses.replace(water, terms=()))
    w = entrained_water(plain, len(model.links) - 1)
    sy, sz = link.section_m
    ky, kz = fin_reduction(link.wetted_m, sz), fin_reduction(link.wetted_m, sy)  # y pushes s_z, z pushes s_y
    return dataclasses.replace(
        w, mass_y=ky * w.mass_y, mass_z=kz * w.mass_z, inertia_y=kz * w.inertia_y, inertia_z=ky * w.inertia_z
    )


def added_mass(model: FishModel, link_index: int) -> tuple[float, float]:
    """Added mass (kg) for motion along the frame's y and added yaw inertia (kg·m², about z).

    The in-plane values of :func:`entrained_water` (all a planar swim uses).
    """
    w = entrained_water(model, link_index)
    return w.mass_y, w.inertia_z


def chain_parameters(model: FishModel, symbolic: bool = False, water: bool = True) -> ChainParameters:
    """The model's parameters as exact numbers, or as named symbols when ``symbolic``.

    ``water=False`` drops the entrained-water added mass and buoyancy (the
    rigid chain, as Pinocchio or sympy.mechanics would model it). Buoyancy
    ``ρ g V`` is split as a force at the COM (inside ``weight``) plus, when
    the centre of buoyancy is elsewhere, the couple ``buoyancy`` ×
    ``buoyancy_offset``; with the two centres together the parameters (and
    so D, h, c) are exactly those of a COM-only model.
    """
    values: dict[se.Symbol, float] = {}

    def par(name: str, value: float) -> se.Basic:
        if symbolic:
            s = se.Symbol(name)
            values[s] = float(value)
            return s
        return _exact(value)

    def angle(name: str, value: float) -> se.Basic:
        """A DH angle; a multiple of π/2 (to 1e-12 rad) becomes exact, so cos(π/2) is 0, not 6e-17."""
        k = quarter_turns(value)
        return par(name, value) if symbolic or k is None else se.pi * k / 2

    dh = tuple(
        (
            angle(f"theta0_{i + 1}", j.theta_offset_rad),
            par(f"d_{i + 1}", j.d_m),
            par(f"a_{i + 1}", j.a_m),
            angle(f"alpha_{i + 1}", j.alpha_rad),
        )
        for i, j in enumerate(model.joints)
    )
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    bodies = []
    for i, link in enumerate(model.links):
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
        inertia = [
            [par(f"Ixx_{i}", ixx), par(f"Ixy_{i}", ixy), par(f"Ixz_{i}", ixz)],
            [None, par(f"Iyy_{i}", iyy), par(f"Iyz_{i}", iyz)],
            [None, None, par(f"Izz_{i}", izz)],
        ]
        for r in range(3):
            for c in range(r):
                inertia[r][c] = inertia[c][r]
        madd, iadd = _water_parameters(model, i, water, par)
        offset = [b - c for b, c in zip(link.buoyancy_centre, link.com_m, strict=True)]
        buoyant = water and link.volume_m3 > 0 and any(offset)
        bodies.append(
            BodyParameters(
                mass=par(f"m_{i}", link.mass_kg),
                com=se.DenseMatrix(3, 1, [par(f"c{ax}_{i}", v) for ax, v in zip("xyz", link.com_m, strict=True)]),
                inertia=se.DenseMatrix(inertia),
                centre=se.DenseMatrix(3, 1, [par(f"g{ax}_{i}", v) for ax, v in zip("xyz", link.centre_m, strict=True)]),
                added_mass=madd,
                added_inertia=iadd,
                weight=par(f"w_{i}", net_weight(model, i, water)),
                buoyancy=par(f"B_{i}", g * rho * link.volume_m3) if buoyant else se.Integer(0),
                buoyancy_offset=(
                    se.DenseMatrix(3, 1, [par(f"b{ax}_{i}", v) for ax, v in zip("xyz", offset, strict=True)])
                    if buoyant
                    else se.zeros(3, 1)
                ),
            )
        )
    return ChainParameters(dh, tuple(bodies), values)


Triple = tuple[se.Basic, se.Basic, se.Basic]


def _water_parameters(model: FishModel, i: int, water: bool, par) -> tuple[Triple, Triple]:
    """Link i's added mass (x, y, z) and added inertia (about x, y, z) as parameters.

    A round section keeps one symbol for both lateral directions (``ma_i``,
    ``Ia_i``) and an exact zero roll term, as the planar derivation always had.
    """
    zero = se.Integer(0)
    if not water:
        m, ia = par(f"ma_{i}", 0.0), par(f"Ia_{i}", 0.0)
        return (zero, m, m), (zero, ia, ia)
    w = entrained_water(model, i)
    surge = par(f"max_{i}", w.mass_x) if w.mass_x else zero
    if w.round:
        m, ia = par(f"ma_{i}", w.mass_y), par(f"Ia_{i}", w.inertia_z)
        return (surge, m, m), (zero, ia, ia)
    return (
        (surge, par(f"may_{i}", w.mass_y), par(f"maz_{i}", w.mass_z)),
        (par(f"Iax_{i}", w.inertia_x), par(f"Iay_{i}", w.inertia_y), par(f"Iaz_{i}", w.inertia_z)),
    )


def _exact(value: float) -> se.Basic:
    """Zeros and small integers stay exact so that they vanish from expressions."""
    if float(value).is_integer() and abs(value) < 1e6:
        return se.Integer(int(value))
    return se.RealDouble(float(value))
