"""Skin-friction laws of the resistive hydrodynamics: the speed factor of the tangential force per link.

:mod:`symfish.water.terms` writes the tangential skin friction on a station of
link ``i`` (per unit length, on the wetted perimeter ``P`` of its section: the
ellipse through the section's two extents, :func:`symfish.water.terms.perimeter_m`,
``π s`` for a round section) as::

    f_t = −½ ρ C P · φ(u) · u τ

with ``u`` the station's axial speed relative to still water and ``C`` the
``friction`` coefficient. The law chooses ``φ`` (model file
``[water] friction_law``):

* ``"quadratic"`` — ``φ = |u|``: constant ``Cf = C``, force ∝ U²;
* ``"ittc57"``, ``"transition"`` — laws whose coefficient follows the Reynolds
  number, given as the mean ``C_F(Re)`` of a body from its nose
  (:mod:`symfish.water.friction_laws`: the ITTC-57 line; Prandtl–Schlichting's
  transition joined to Blasius), each times Hoerner's form factor ``1 + k``
  of the body (:func:`form_factor`). On a link spanning ``[x_a, x_b]`` of arc
  length from the nose, moving axially at ``U``, the friction is the body's
  over ``[0, x_b]`` minus that over ``[0, x_a]``: ``φ = U (1 + k) (x_b C_F(U x_b/ν)
  − x_a C_F(U x_a/ν)) / ℓ`` (:func:`mean_law_speed`; ``C`` is the multiple of it:
  1 = a smooth body). For Blasius' mean law this difference is exactly the
  laminar law below;
* ``"laminar"`` — Blasius' flat-plate boundary layer, started at the nose:
  the local skin-friction coefficient at arc length ``x`` from the nose is
  ``c_f(x) = 0.664 / √Re_x``, ``Re_x = |u| x / ν``, so the force ∝ U^1.5
  (``C`` is then the multiple of Blasius' value: 1 = a smooth flat plate).
  On a rigid straight link ``u`` is the same at every station (``τ̇ ⊥ τ``),
  so the link's mean of ``c_f`` is exact in closed form,
  ``0.664 √(ν/|u|) · 2 (√x_b − √x_a) / ℓ`` over the link's span
  ``[x_a, x_b]`` of arc length, and ``φ = k_i |u|^½`` with
  ``k_i = 0.664 √ν · 2 (√x_b − √x_a) / ℓ``.

``|u|`` is regularised as ``√(u² + ε²)`` (and ``|u|^½`` as ``(u² + ε²)^¼``) so
both laws are smooth for the optimiser and the sensitivities. ASSUMED for the
laminar law: the links are in series from the nose (link 0 is the head), the
boundary layer starts at the nose and stays laminar and attached along the
body (Re ≈ 10⁴–10⁵ for the bundled fish), and the body's undulation does not
change it (a real swimmer's boundary layer is thinned by it: the multiple
``C`` absorbs that, as it absorbs the wetted-perimeter assumption).
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca

from symfish.infra.errors import BadValue, SimulationError
from symfish.model.fish import FishModel
from symfish.water.catalogue import FRICTION_LAWS
from symfish.water.friction_laws import MEAN_LAWS, hoerner_form_factor

__all__ = [
    "FRICTION_LAWS",
    "BLASIUS_LOCAL",
    "friction_speed",
    "laminar_factor",
    "with_friction_law",
    "form_factor",
    "mean_law_speed",
    "link_span_m",
]
BLASIUS_LOCAL = 0.664  #: Blasius: local c_f √Re_x of a laminar flat-plate boundary layer


def laminar_factor(model: FishModel, i: int) -> float:
    """``k_i = 0.664 √ν · 2 (√x_b − √x_a) / ℓ_i`` (m^½ s^-½) of link ``i`` (module docstring)."""
    xa, xb = link_span_m(model, i)
    length = model.links[i].wetted_m
    nu = model.water.kinematic_viscosity_m2_s
    if length <= 0.0:  # a zero-length link (a joint bracket) has no stations' weight: the local value
        return BLASIUS_LOCAL * math.sqrt(nu / xa) if xa > 0.0 else 0.0
    return BLASIUS_LOCAL * math.sqrt(nu) * 2.0 * (math.sqrt(xb) - math.sqrt(xa)) / length


def link_span_m(model: FishModel, i: int) -> tuple[float, float]:
    """``(x_a, x_b)``: arc length (m) from the nose to the front and rear end of link ``i``'s wetted part
    (links in series; the whole link unless its file gives ``wetted_length_m``)."""
    xa = sum(link.length_m for link in model.links[:i])
    link = model.links[i]
    if link.wetted_length_m is None:
        return xa, xa + link.length_m
    front = xa + link.length_m - (link.centre_m[0] + link.wetted_length_m / 2.0)
    return front, front + link.wetted_length_m


def form_factor(model: FishModel) -> float:
    """Hoerner's ``1 + k`` of the body: diameter the head's (link 0's) larger extent, length the chain's.
    ASSUMED: the head is the thickest section (the caudal fin's span is not a thickness)."""
    return hoerner_form_factor(max(model.links[0].section_m), sum(link.length_m for link in model.links))


def mean_law_speed(model: FishModel, i: int, speed2: ca.SX, eps2: float) -> ca.SX:
    """``φ`` (m/s) of link ``i`` under a mean-``C_F`` law at axial speed ``√(speed2 + ε²)`` (module docstring);
    a zero-length link takes the local value ``(1 + k) C_F(U x_a/ν) U``."""
    law = MEAN_LAWS[model.water.friction_law]
    nu, U = model.water.kinematic_viscosity_m2_s, ca.sqrt(speed2 + eps2)
    xa, xb = link_span_m(model, i)
    length = xb - xa
    head = xa * law(U * xa / nu) if xa > 0.0 else 0.0
    mean = law(U * xa / nu) if length <= 0.0 else (xb * law(U * xb / nu) - head) / length
    return form_factor(model) * mean * U


def friction_speed(model: FishModel, i: int, u: ca.SX, eps2: float) -> ca.SX:
    """``φ(u)`` of link ``i`` under the model's friction law (m/s for quadratic; see the docstring)."""
    law = model.water.friction_law
    if law == "quadratic":
        return ca.sqrt(u * u + eps2)
    if law == "laminar":
        return laminar_factor(model, i) * (u * u + eps2) ** 0.25
    if law in MEAN_LAWS:
        return mean_law_speed(model, i, u * u, eps2)
    raise SimulationError(
        "unknown friction law", [BadValue("water.friction_law", law, " or ".join(FRICTION_LAWS), model.path or "")]
    )


def with_friction_law(model: FishModel, law: str) -> FishModel:
    """``model`` with ``[water] friction_law = law``; a changed law starts its coefficient at 1.

    The friction coefficient means a different thing under each law (Cf itself,
    or the multiple of the law's smooth plate or body), so switching law resets it to 1 (the
    smooth plate; 1 is also a valid, if large, quadratic Cf).
    """
    if law not in FRICTION_LAWS:
        raise SimulationError("unknown friction law", [BadValue("friction_law", law, " or ".join(FRICTION_LAWS))])
    if law == model.water.friction_law:
        return model
    water = dataclasses.replace(model.water, friction_law=law, friction_coefficient=1.0)
    return dataclasses.replace(model, water=water, sha256=f"{model.sha256}:friction_law={law}")
