"""What each hydrodynamic coefficient is: name, model-file key, physical range and its source, units.

Plain data (no CasADi, no model): :mod:`symfish.model` reads the ``[water]``
table against it, :mod:`symfish.water.records` joins it with a model's values,
and every consumer (swim, identify, optimise, the calibrated-file writer, URDF
import) reads the coefficients by name from those records — never by position.

A model's coefficients are the four of today's terms, in this order,
``added_mass, drag, friction, trailing_edge`` (:data:`CORE`), then those of
each optional term its ``[water] terms`` list names, in that order
(:data:`OPTIONAL`). The range is physical, not a search box: a fit that ends on
it says the model lacks something (:mod:`symfish.identify.fit`).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "CoefficientSpec",
    "CORE",
    "OPTIONAL",
    "LAMINAR_FRICTION",
    "BODY_FRICTION",
    "FRICTION_LAWS",
    "term_specs",
    "spec",
]

#: the skin-friction laws of ``[water] friction_law`` (:mod:`symfish.water.skin_friction`)
FRICTION_LAWS = ("quadratic", "laminar", "ittc57", "transition")


@dataclass(frozen=True)
class CoefficientSpec:
    """One coefficient: ``name`` (runtime), ``key`` in ``[water]``, ``default``, physical range
    ``(lo, hi)`` with its ``source``, ``units``, whether the recordings can ``identify`` it, its ``term``."""

    name: str
    key: str
    default: float
    lo: float
    hi: float
    source: str
    units: str
    identifiable: bool
    term: str


#: today's terms' coefficients, in the order of the runtime vector's first four entries
CORE = (
    CoefficientSpec(
        "added_mass",
        "added_mass_coefficient",
        1.0,
        0.5,
        1.5,
        "slender-body theory gives 1 (Lighthill 1960); 0.5–1.5 brackets measured sections (issue 20's floor)",
        "1 (multiple of ¼πρs² per length)",
        True,
        "added_mass",
    ),
    CoefficientSpec(
        "drag",
        "drag_coefficient",
        1.5,
        0.2,
        3.0,
        "cross-flow drag of cylinders ≈ 1.2 and flat plates ≈ 2 (Hoerner 1965, ch. 3)",
        "1 (C_D on the projected extent)",
        True,
        "normal_drag",
    ),
    CoefficientSpec(
        "friction",
        "friction_coefficient",
        0.02,
        0.002,
        0.05,
        "smooth-plate mean C_f 0.004–0.013 at Re 1e4–1e6 (Blasius, ITTC-57), up to 4× for an "
        "undulating body (Ehrenstein & Eloy 2013)",
        "1 (C_f on the wetted perimeter)",
        True,
        "skin_friction",
    ),
    CoefficientSpec(
        "trailing_edge",
        "trailing_edge_scale",
        1.0,
        0.25,
        1.5,
        "1 = Lighthill's elongated-body force (Lighthill 1971); finite-span losses of a "
        "low-aspect-ratio fin lower it (Candelier et al. 2011)",
        "1 (multiple of Lighthill's)",
        True,
        "trailing_edge",
    ),
)

#: the friction coefficient under the laminar law: the multiple of Blasius' flat-plate value
LAMINAR_FRICTION = CoefficientSpec(
    "friction",
    "friction_coefficient",
    1.0,
    0.5,
    10.0,
    "1 = a smooth flat plate (Blasius); boundary-layer thinning by the undulation raises it 2–5× "
    "(Bone & Lighthill; Ehrenstein & Eloy 2013)",
    "1 (multiple of Blasius' 0.664/√Re_x)",
    True,
    "skin_friction",
)

#: the friction coefficient under the Reynolds-dependent body laws (ITTC-57, transition): the multiple of the
#: law's smooth body (with its form factor)
BODY_FRICTION = CoefficientSpec(
    "friction",
    "friction_coefficient",
    1.0,
    0.5,
    5.0,
    "1 = a smooth body of revolution (the law's C_F(Re) times Hoerner's form factor); the normal motion of an "
    "undulating body thins its boundary layer, raising friction 1.5–5× (Bone & Lighthill 1974; Ehrenstein & "
    "Eloy 2013; Anderson, McGillis & Grosenbaugh 2001 measured 1.5–3× on swimming fish)",
    "1 (multiple of the law's (1 + k) C_F(Re))",
    True,
    "skin_friction",
)

#: optional terms (named in ``[water] terms``) and their coefficients
OPTIONAL: dict[str, tuple[CoefficientSpec, ...]] = {
    "head_form_drag": (
        CoefficientSpec(
            "form_drag",
            "form_drag_coefficient",
            0.5,
            0.05,
            1.2,
            "axial pressure drag on the frontal area: streamlined nose 0.05–0.1, hemisphere 0.3, flat-faced "
            "cylinder 0.8 (Hoerner 1965, ch. 3)",
            "1 (C_D on the head's frontal area)",
            True,
            "head_form_drag",
        ),
    ),
    "boundary_layer_thinning": (
        CoefficientSpec(
            "thinning",
            "boundary_layer_thinning",
            1.0,
            0.1,
            30.0,
            "friction raised 1.5–5× by the normal motion of the body (Bone & Lighthill 1974; Ehrenstein & Eloy 2013)",
            "1 (weight of v_n² in the slip speed)",
            True,
            "boundary_layer_thinning",
        ),
    ),
    "swept_area_drag": (
        CoefficientSpec(
            "swept_drag",
            "swept_area_drag_coefficient",
            0.5,
            0.0,
            2.0,
            "phenomenological (Gibouin et al. 2018's amplitude-dependent drag): 0 = none, as slender-body theory "
            "and the cross-flow principle have it; up to a broadside plate's C_D ≈ 2 on the swept area (Hoerner 1965)",
            "1 (C_D on the frontal area the section sweeps, h |sin θ| per length)",
            True,
            "swept_area_drag",
        ),
    ),
    "trailing_edge_stall": (
        CoefficientSpec(
            "stall_ratio",
            "trailing_edge_stall_ratio",
            1.5,
            0.3,
            10.0,
            "flow separation at the fin above St ≈ 0.4 (Triantafyllou et al. 1993; Anderson et al. 1998): half "
            "the force lost at a tip lateral/forward speed ratio of order 1",
            "1 (w_n/u at half force)",
            True,
            "trailing_edge_stall",
        ),
    ),
    "fin_separation": (
        CoefficientSpec(
            "separation",
            "fin_separation_fraction",
            0.5,
            0.0,
            1.0,
            "0 = attached flow, Lighthill's (Jones 1946) full leading-edge suction; 1 = a separated sharp edge, "
            "the force normal to the plate (Kirchhoff 1869; Polhamus 1966)",
            "1 (fraction of the fin's leading-edge suction lost)",
            True,
            "fin_separation",
        ),
    ),
    # Lamb's finite-length added mass of the head, surge included: from its geometry, no coefficient
    "head_added_mass": (),
    # the caudal fin's added mass as a plate of its chord and span (times Cm): from its geometry
    "fin_added_mass": (),
}


def term_specs(terms: tuple[str, ...]) -> tuple[CoefficientSpec, ...]:
    """The coefficients the optional ``terms`` own, in order."""
    return tuple(s for t in terms for s in OPTIONAL[t])


def spec(name: str, friction_law: str = "quadratic", terms: tuple[str, ...] = ()) -> CoefficientSpec:
    """The spec of coefficient ``name`` (the friction coefficient's depends on the law)."""
    if name == "friction" and friction_law == "laminar":
        return LAMINAR_FRICTION
    if name == "friction" and friction_law in ("ittc57", "transition"):
        return BODY_FRICTION
    for s in CORE + term_specs(terms):
        if s.name == name:
            return s
    raise KeyError(name)
