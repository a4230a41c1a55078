"""Hydrodynamic terms as parts: the protocol, and today's terms (SPEC §9).

A term has a ``name``, the coefficients it ``owns`` (records of
:mod:`symfish.water.records`, by name) and what it adds to one link, written
once in the link's own geometry — its axes ``(τ, e_y, e_z)``, the velocity of
the centre of its wetted part (``centre_m``) and the rate of its axis (:class:`LinkMotion`). Those
vectors are world columns in the world-frame pass and constants in the
link-frame pass; the term does not know which. What it adds is one of:

* :class:`DistributedTerm` — a force per unit length at a station of the axis
  (``station``), integrated by Gauss–Legendre over the link;
* :class:`PointTerm` — a force at a point of the axis (``point``: offset from
  the centre and force);
* :class:`RollTerm` — a moment about the link axis from its roll rate (``roll``);
* :class:`InertiaTerm` — entrained water that belongs in ``D`` (no wrench; the
  derived dynamics carry it, :func:`symfish.derive.params.entrained_water`, and
  the runtime-coefficient swims blend it, :mod:`symfish.swim.coefficients`).

:mod:`symfish.water.hydro` derives the world-frame generalised forces, the
link-frame wrenches of the head-frame Newton–Euler pass and the diagnostics
from the same list (:func:`symfish.water.registry.model_terms`). Adding a term
is one class here (or in :mod:`symfish.water.fish_terms`), its coefficient in
:mod:`symfish.water.catalogue`, its test, and its name in a model file's
``[water] terms``.

Today's terms (a model naming no optional term has exactly these):
:class:`AddedMass`, :class:`TrailingEdge`, :class:`NormalDrag`,
:class:`SkinFriction`, :class:`RollDrag` (formulas in :mod:`symfish.water.hydro`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
from scipy.special import ellipe

from symfish.model.fish import FishModel, Link
from symfish.water.lamb import fin_reduction
from symfish.water.records import coefficient_records
from symfish.water.skin_friction import friction_speed

__all__ = [
    "LinkMotion",
    "Coefs",
    "Term",
    "DistributedTerm",
    "PointTerm",
    "RollTerm",
    "InertiaTerm",
    "AddedMass",
    "TrailingEdge",
    "NormalDrag",
    "SkinFriction",
    "RollDrag",
    "CORE_TERMS",
    "trailing_edge_masses",
    "fin_reductions",
    "perimeter_m",
    "cross_flow_factor",
]


@dataclass(frozen=True)
class LinkMotion:
    """Link ``index`` seen by a term: axes ``frame = (τ, e_y, e_z)`` (τ headward), the velocity
    ``vc`` of its wetted part's centre ``centre_m`` (m/s) and the rate ``dtau`` of τ (1/s); ``roll_rate`` ω_x (rad/s)
    for a non-round section (None for a round one)."""

    index: int
    link: Link
    frame: tuple[ca.SX, ca.SX, ca.SX]
    vc: ca.SX
    dtau: ca.SX
    roll_rate: ca.SX | None = None
    #: in the link frame, the twist ``(ω, v)`` of the frame origin and the centre ``r_c`` (None in the world)
    twist: tuple[ca.SX, ca.SX, ca.DM] | None = None

    def velocity(self, s: float) -> ca.SX:
        """Velocity (m/s) of the axis point at offset ``s`` (m, headward) from the centre."""
        return self.vc + s * self.dtau

    def point_velocity(self, s: float) -> ca.SX:
        """The same, as a point force's velocity: in the link frame ``v + ω × (r_c + s e_x)``."""
        if self.twist is None:  # behind the centre as ``v_c − |s| τ̇``: CasADi then cancels ``v_c``'s own τ̇ part
            return self.vc - (-s) * self.dtau if s < 0 else self.vc + s * self.dtau
        omega, v, r_c = self.twist
        return v + ca.cross(omega, r_c + s * ca.DM([1.0, 0.0, 0.0]))


class Coefs:
    """The coefficients a term reads, by name: the model file's floats, or the runtime input ``c``."""

    def __init__(self, model: FishModel, c: ca.SX | None = None) -> None:
        records = coefficient_records(model)
        self.runtime = c is not None
        self._values = {r.name: (r.value if c is None else c[i]) for i, r in enumerate(records)}

    def __getitem__(self, name: str) -> float | ca.SX:
        return self._values[name]


class Term:
    """A hydrodynamic term (module docstring). ``switch``: the :class:`~symfish.water.hydro.HydroOptions`
    flag that turns it off (None: always on); ``group``: its diagnostics output ``Q_<group>``."""

    name: ClassVar[str]
    owns: ClassVar[tuple[str, ...]] = ()
    switch: ClassVar[str | None] = None
    group: ClassVar[str] = ""

    def applies(self, model: FishModel, i: int) -> bool:
        """Whether it loads link ``i`` of ``model``."""
        return True


class DistributedTerm(Term):
    """A force per unit length along the link axis."""

    def station(self, model: FishModel, k: LinkMotion, v: ca.SX, u: ca.SX, vn: ca.SX, c: Coefs, eps2: float) -> ca.SX:
        """Force per unit length (N/m) at a station moving at ``v`` (``u = v·τ``, ``vn = v − u τ``)."""
        raise NotImplementedError


class PointTerm(Term):
    """A force at a point of the link axis."""

    def point(self, model: FishModel, k: LinkMotion, c: Coefs, eps: float) -> tuple[float, ca.SX]:
        """``(s, F)``: offset (m, headward from the centre) and force (N)."""
        raise NotImplementedError


class RollTerm(Term):
    """A moment about the link axis from its roll rate."""

    def roll(self, model: FishModel, link: Link, wx: ca.SX, c: Coefs, eps: float) -> ca.SX:
        """Moment about the axis (N·m) at roll rate ``wx`` (rad/s)."""
        raise NotImplementedError


class InertiaTerm(Term):
    """Entrained water in ``D`` (no wrench)."""


def cross_flow_factor(model: FishModel, k: LinkMotion, vn: ca.SX, coefficient: ca.SX, eps2: float) -> ca.SX:
    """``−½ ρ C √(s_z² v_y² + s_y² v_z² + ε² s_y s_z)`` (round: ``−½ ρ C s √(|v_n|² + ε²)``, N·s/m²):
    a quadratic drag per unit length on the frontal width a section shows its normal velocity ``v_n``
    (``(v_y, v_z)`` in the section's axes), times the direction it acts along (:class:`NormalDrag`: ``v_n``)."""
    kk = 0.5 * model.water.density_kg_m3 * coefficient
    sy, sz = k.link.section_m
    if sy == sz:
        return -kk * sz * ca.sqrt(ca.dot(vn, vn) + eps2)
    vy, vz = ca.dot(vn, k.frame[1]), ca.dot(vn, k.frame[2])
    return -kk * ca.sqrt(sz * sz * vy * vy + sy * sy * vz * vz + eps2 * sy * sz)


def perimeter_m(section: tuple[float, float]) -> float:
    """Perimeter (m) of an elliptic section of extents ``(s_y, s_z)``: ``π s`` when round, else
    ``4 a E(1 − b²/a²)`` (a ≥ b the half-extents, E the complete elliptic integral of the second kind)."""
    sy, sz = section
    if sy == sz:
        return math.pi * sz
    a, b = max(sy, sz) / 2, min(sy, sz) / 2
    return float(4 * a * ellipe(1 - (b / a) ** 2))


def trailing_edge_masses(model: FishModel) -> tuple[float, float]:
    """Added mass per unit length of the caudal fin's section for motion along its frame's y and z
    (kg/m): ``Cm · ¼ π ρ s_z²`` and ``Cm · ¼ π ρ s_y²`` (``(s_y, s_z) = Link.section_m``), times the
    file's ``trailing_edge_scale`` (default 1) and, with the ``fin_added_mass`` term, the plate's
    reduction (:func:`fin_reductions`)."""
    w = model.water
    k = w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3
    sy, sz = model.links[-1].section_m
    m = (k * sz**2, k * sy**2)
    if "fin_added_mass" in w.terms:
        ky, kz = fin_reductions(model)
        m = (m[0] * ky, m[1] * kz)
    return m if w.trailing_edge_scale == 1.0 else (m[0] * w.trailing_edge_scale, m[1] * w.trailing_edge_scale)


def fin_reductions(model: FishModel) -> tuple[float, float]:
    """The ``fin_added_mass`` term's factors on the fin's added mass along y and z (1, 1 without the term):
    the plate of the last link's wetted length and span over strip theory (:func:`symfish.water.lamb.fin_reduction`)."""
    if "fin_added_mass" not in model.water.terms:
        return 1.0, 1.0
    link = model.links[-1]
    return fin_reduction(link.wetted_m, link.section_m[1]), fin_reduction(link.wetted_m, link.section_m[0])


class AddedMass(InertiaTerm):
    """Ideal-fluid reactive load: each link's entrained water ``Cm ¼ π ρ s² ℓ`` in ``D`` and ``C``
    (Lighthill's ``−d/dt ∫ m w n da``, link by link; :func:`symfish.derive.params.entrained_water`)."""

    name, owns, group = "added_mass", ("added_mass",), "added_mass"


class TrailingEdge(PointTerm):
    """Lighthill's (1971) large-amplitude trailing-edge force at the tail tip,
    ``F_te = −u M w_n + ½ (w_nᵀ M w_n) τ``, ``M = m_y e_y e_yᵀ + m_z e_z e_zᵀ`` (kg/m)
    (Candelier, Boyer & Leroyer 2011; Porez, Boyer & Ijspeert 2014); ``m_y``, ``m_z`` the tail
    section's added masses times ``trailing_edge`` (:func:`trailing_edge_masses`)."""

    name, owns, switch, group = "trailing_edge", ("trailing_edge",), "trailing_edge", "te"

    def applies(self, model: FishModel, i: int) -> bool:
        return i == len(model.links) - 1

    def point(self, model: FishModel, k: LinkMotion, c: Coefs, eps: float) -> tuple[float, ca.SX]:
        s = -k.link.wetted_m / 2.0
        return s, self.force(model, k.point_velocity(s), k.frame, c)

    @staticmethod
    def force(model: FishModel, v: ca.SX, frame: tuple[ca.SX, ca.SX, ca.SX], c: Coefs) -> ca.SX:
        """``F_te`` (N) at tip velocity ``v`` (m/s); round section: ``M w_n = m w_n``."""
        tau, ey, ez = frame
        u = ca.dot(v, tau)
        wn = v - u * tau
        if not c.runtime:
            my, mz = trailing_edge_masses(model)
        else:
            kk = c["added_mass"] * c["trailing_edge"] * 0.25 * math.pi * model.water.density_kg_m3
            sy, sz = model.links[-1].section_m
            my, mz = kk * sz**2, kk * sy**2
            if "fin_added_mass" in model.water.terms:
                ky, kz = fin_reductions(model)
                my, mz = my * ky, mz * kz
        if model.links[-1].section_m[0] == model.links[-1].section_m[1]:
            return -my * u * wn + 0.5 * my * ca.dot(wn, wn) * tau
        wy, wz = ca.dot(wn, ey), ca.dot(wn, ez)
        Mw = my * wy * ey + mz * wz * ez
        return -u * Mw + 0.5 * (wy * my * wy + wz * mz * wz) * tau


class NormalDrag(DistributedTerm):
    """Quadratic cross-flow drag per unit length ``−½ ρ Cd √(s_z² v_y² + s_y² v_z²) v_n``
    (round: ``−½ ρ Cd s |v_n| v_n``; Hoerner 1965's cross-flow drag of a section)."""

    name, owns, switch, group = "normal_drag", ("drag",), "drag", "drag"

    def station(self, model: FishModel, k: LinkMotion, v: ca.SX, u: ca.SX, vn: ca.SX, c: Coefs, eps2: float) -> ca.SX:
        return cross_flow_factor(model, k, vn, c["drag"], eps2) * vn


class SkinFriction(DistributedTerm):
    """Tangential skin friction ``−½ ρ Cf P φ(u) u τ`` on the section's perimeter P, ``φ`` by the
    ``[water] friction_law`` (:mod:`symfish.water.skin_friction`)."""

    name, owns, switch, group = "skin_friction", ("friction",), "friction", "friction"

    def station(self, model: FishModel, k: LinkMotion, v: ca.SX, u: ca.SX, vn: ca.SX, c: Coefs, eps2: float) -> ca.SX:
        rho = model.water.density_kg_m3
        return (
            -0.5
            * rho
            * c["friction"]
            * perimeter_m(k.link.section_m)
            * friction_speed(model, k.index, u, eps2)
            * u
            * k.frame[0]
        )


class RollDrag(RollTerm):
    """Roll drag of a non-round section, ``M_x = −¼ ρ Cd (a² − b²)² |ω_x| ω_x`` per unit length
    (a flat plate of half-width a: ``2 ∫₀ᵃ ½ ρ Cd (ω r)² r dr``; zero for a round section)."""

    name, switch, group = "roll_drag", "drag", "drag"

    def applies(self, model: FishModel, i: int) -> bool:
        return model.links[i].section_m[0] != model.links[i].section_m[1]

    def roll(self, model: FishModel, link: Link, wx: ca.SX, c: Coefs, eps: float) -> ca.SX:
        kk = 0.25 * model.water.density_kg_m3 * c["drag"]
        a, b = link.section_m[0] / 2, link.section_m[1] / 2
        rate = ca.sqrt(wx * wx + (eps / max(a, b)) ** 2)
        return -kk * (a * a - b * b) ** 2 * link.wetted_m * rate * wx


#: today's terms, in the order their loads are summed
CORE_TERMS: tuple[Term, ...] = (AddedMass(), TrailingEdge(), NormalDrag(), SkinFriction(), RollDrag())
