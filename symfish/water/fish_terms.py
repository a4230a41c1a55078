"""Optional hydrodynamic terms a model names in ``[water] terms`` (each with its reference and its test).

A model naming none of them swims exactly as before (their loads are not
built). Each term's coefficient — name, ``[water]`` key, default, physical
range and its source — is in :data:`symfish.water.catalogue.OPTIONAL`.

* :class:`HeadFormDrag` (``head_form_drag``) — pressure drag of the blunt nose;
* :class:`BoundaryLayerThinning` (``boundary_layer_thinning``) — skin friction raised by the
  undulation;
* :class:`SweptAreaDrag` (``swept_area_drag``) — an axial drag growing with the undulation (phenomenological,
  on the frontal area a section sweeps);
* :class:`TrailingEdgeStall` (``trailing_edge_stall``) — the trailing-edge force lost when the
  fin's lateral speed dominates the forward one (high Strouhal number);
* :class:`HeadAddedMass` (``head_added_mass``) — the head's added mass, yaw inertia and surge
  added mass as a body of finite length (Lamb's coefficients);
* :class:`FinAddedMass` (``fin_added_mass``) — the caudal fin's added mass as a plate, not a strip;
* :class:`~symfish.water.fin_terms.FinSeparation` (``fin_separation``) — the leading-edge suction a
  separated fin loses (:mod:`symfish.water.fin_terms`).
"""

from __future__ import annotations

import math

import casadi as ca

from symfish.model.fish import FishModel
from symfish.water.friction_laws import MEAN_LAWS
from symfish.water.skin_friction import friction_speed, mean_law_speed
from symfish.water.terms import (
    Coefs,
    DistributedTerm,
    InertiaTerm,
    LinkMotion,
    PointTerm,
    TrailingEdge,
    cross_flow_factor,
    perimeter_m,
)

__all__ = [
    "HeadFormDrag",
    "BoundaryLayerThinning",
    "SweptAreaDrag",
    "TrailingEdgeStall",
    "HeadAddedMass",
    "FinAddedMass",
    "frontal_area_m2",
]


def frontal_area_m2(model: FishModel) -> float:
    """Frontal area (m²) of the head: the ellipse of link 0's section, ``π/4 s_y s_z``."""
    sy, sz = model.links[0].section_m
    return 0.25 * math.pi * sy * sz


class HeadFormDrag(PointTerm):
    """Form (pressure) drag of the blunt head, at the nose, along the head axis:
    ``F = −½ ρ C_D A |u| u τ``, ``u = v_nose · τ``, ``A`` = :func:`frontal_area_m2`.

    The axial drag of a body of revolution with a blunt front is dominated by
    the pressure on its face: Hoerner (1965, *Fluid-Dynamic Drag*, ch. 3)
    gives ``C_D ≈ 0.8`` for a flat-faced cylinder, ≈ 0.3 for a hemispherical
    nose and ≈ 0.05–0.1 for a streamlined one, on the frontal area. Today's
    model has only skin friction along the axis. ``|u|`` regularised as ``√(u² + ε²)``.
    """

    name, owns, group = "head_form_drag", ("form_drag",), "head_form_drag"

    def applies(self, model: FishModel, i: int) -> bool:
        return i == 0

    def point(self, model: FishModel, k: LinkMotion, c: Coefs, eps: float) -> tuple[float, ca.SX]:
        s = k.link.wetted_m / 2.0
        tau = k.frame[0]
        u = ca.dot(k.point_velocity(s), tau)
        area = frontal_area_m2(model)
        return s, -0.5 * model.water.density_kg_m3 * c["form_drag"] * area * ca.sqrt(u * u + eps * eps) * u * tau


class BoundaryLayerThinning(DistributedTerm):
    """Skin friction raised by the section's normal motion: the friction law evaluated at the slip
    speed ``√(u² + γ v_n²)`` instead of ``|u|``, added as the difference

    ``f = −½ ρ C P [φ(√(u² + γ v_n²)) − φ(|u|)]/|u|·u τ`` (``φ`` the model's friction law's speed factor),

    so the friction of a link grows by ``(1 + γ (v_n/u)²)^{1/4}`` under the laminar law and by
    ``(1 + γ (v_n/u)²)^{1/2}`` under the quadratic one; under a law of the Reynolds number
    (ITTC-57, transition) ``φ`` is evaluated at the slip speed itself. Bone & Lighthill (1974) argued that a
    section moving normally to itself thins its boundary layer, raising friction several-fold;
    Ehrenstein & Eloy (2013, JFM 715) computed the increase for an undulating plate (friction
    scaling with the square root of the normal speed at large amplitude, the laminar form above).
    ``γ`` (dimensionless) is ``thinning``.
    """

    name, owns, switch, group = "boundary_layer_thinning", ("thinning",), "friction", "boundary_layer_thinning"

    def station(self, model: FishModel, k: LinkMotion, v: ca.SX, u: ca.SX, vn: ca.SX, c: Coefs, eps2: float) -> ca.SX:
        slip2 = u * u + c["thinning"] * ca.dot(vn, vn)
        base = friction_speed(model, k.index, u, eps2)
        rho = model.water.density_kg_m3
        if model.water.friction_law in MEAN_LAWS:  # a law of Re: evaluated at the slip speed itself
            extra = mean_law_speed(model, k.index, slip2, eps2) - base
            return -0.5 * rho * c["friction"] * perimeter_m(k.link.section_m) * extra * u * k.frame[0]
        # φ(u)·u at the slip speed: φ scales as |u|^p, so φ(slip) = φ(u)·((slip² + ε²)/(u² + ε²))^{p/2}
        power = 0.25 if model.water.friction_law == "laminar" else 0.5
        ratio = ((slip2 + eps2) / (u * u + eps2)) ** power
        return -0.5 * rho * c["friction"] * perimeter_m(k.link.section_m) * base * (ratio - 1.0) * u * k.frame[0]


class SweptAreaDrag(DistributedTerm):
    """An axial drag growing with the undulation, phenomenological: per unit length

    ``f = −½ ρ C_A √(s_z² v_y² + s_y² v_z²) u τ`` (round: ``−½ ρ C_A s |v_n| u τ``),

    ``u = v·τ``, ``v_n = v − u τ`` = ``(v_y, v_z)`` in the section's axes, ``C_A`` = ``swept_drag``:
    the drag ``½ ρ C_A h |sin θ| |v|²`` of the frontal area ``h |sin θ|`` a section of height ``h`` at
    angle θ to its velocity would show a bluff body, taken along the axis only. It is not slender-body
    physics: there the pressure force on a yawed section is normal to it (Hoerner 1965's cross-flow
    principle, :class:`~symfish.water.terms.NormalDrag`), and the axial force is skin friction alone,
    so ``C_A = 0``. It is the amplitude-dependent drag Gibouin, Raufaste, Bouret & Argentina (2018,
    Phys. Fluids 30, 091901) report for a swimming robotic fish, written section by section (a
    time-local form of ours: the swept area from the section's normal speed, not from the beat's
    amplitude), for a fit to say whether a recording asks for it. A straight fish has none.
    """

    name, owns, switch, group = "swept_area_drag", ("swept_drag",), "drag", "swept_area_drag"

    def station(self, model: FishModel, k: LinkMotion, v: ca.SX, u: ca.SX, vn: ca.SX, c: Coefs, eps2: float) -> ca.SX:
        return cross_flow_factor(model, k, vn, c["swept_drag"], eps2) * u * k.frame[0]


class TrailingEdgeStall(PointTerm):
    """The trailing-edge force lost at high Strouhal number: ``−F_te r²/(1 + r²)``,
    ``r² = |w_n|² / (κ² (u² + ε²))`` at the tail tip, so the total trailing-edge force is
    ``F_te / (1 + (w_n/(κ u))²)``.

    Lighthill's force assumes the flow leaves the fin's edge smoothly. When the
    tip's lateral speed ``w_n`` is large against the forward speed ``u`` (tip
    Strouhal number ``St = 2 f A / U`` far above the 0.2–0.4 of efficient
    swimmers, Triantafyllou et al. 1993), the fin meets the water at a large
    angle of attack and the flow separates: thrust efficiency falls (heaving
    and pitching foils: Anderson et al. 1998, JFM 360, efficiency past its
    peak at St ≈ 0.3–0.4 falling with St). ``κ`` (``stall_ratio``) is the
    ratio ``w_n/u`` at which half of the force is lost. Phenomenological, chosen
    because the recordings show the model too efficient at St 1.7 and not at
    St 0.5 (issue 20).
    """

    name, owns, switch, group = "trailing_edge_stall", ("stall_ratio",), "trailing_edge", "trailing_edge_stall"

    def applies(self, model: FishModel, i: int) -> bool:
        return i == len(model.links) - 1

    def point(self, model: FishModel, k: LinkMotion, c: Coefs, eps: float) -> tuple[float, ca.SX]:
        s = -k.link.wetted_m / 2.0
        v = k.point_velocity(s)
        tau = k.frame[0]
        u = ca.dot(v, tau)
        wn = v - u * tau
        r2 = ca.dot(wn, wn) / (c["stall_ratio"] ** 2 * (u * u + eps * eps))
        return s, -TrailingEdge.force(model, v, k.frame, c) * r2 / (1.0 + r2)


class HeadAddedMass(InertiaTerm):
    """The head's entrained water as a body of finite length (Lamb 1932, §373): surge ``k₁ ρ V``, sway and
    yaw the strip values times Lamb's ``k₂`` and ``k'`` for the head's length-to-height ratio, none scaled
    by the fitted ``added_mass`` (:mod:`symfish.water.lamb`; in ``D`` through
    :func:`symfish.derive.params.entrained_water`). Strip theory overstates a short, deep head's lateral
    added mass and yaw inertia and gives no surge added mass at all: the head's recoil and surge
    oscillation within a beat are what they set."""

    name, group = "head_added_mass", "head_added_mass"


class FinAddedMass(InertiaTerm):
    """The caudal fin's added mass as a thin plate of the last link's chord ℓ and span s moving normal to
    itself, ``C_A ρ (π/4) a² b`` (a ≤ b its sides; DNV-RP-C205 Table A-2 after Meyerhoff 1970), instead
    of strip theory's ``¼ π ρ s² ℓ`` (which assumes ℓ ≫ s): a factor :func:`~symfish.water.lamb.fin_reduction`
    on the last link's entrained water (in ``D``) and on the trailing-edge mass, both still times the fitted
    ``added_mass``. For srl_tendon_fish's 0.06 × 0.20 m fin plate it is 0.25; the fits without it ended with
    ``added_mass × trailing_edge`` at 0.14–0.25 — the missing physics they compensated for."""

    name, group = "fin_added_mass", "fin_added_mass"
