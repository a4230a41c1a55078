"""3-D body waves: a midline with a lateral and a vertical component, ``(h_y, h_z)``.

Wave frame (as for the planar families, see :mod:`symfish.gait.chain`): x (m)
from the nose (0) to the tail (L), y to the fish's right, z up; a
right-handed frame. The planar families are the special case ``h_z = 0``.

- ``helical`` — ``h_y = a(x) sin φ``, ``h_z = −s·a(x) cos φ`` with the cubic
  envelope ``a(x) = c1 x + c2 x² + c3 x³`` of eq 8 and the paper phase
  ``φ = kx + 2πft`` (registered with the paper convention: the default
  direction travels tailward). ``|h| = a(x)`` everywhere: each station
  circles the body axis. ``handedness`` ``s = +1`` makes the midline a
  right-handed helix in the wave frame (at fixed t the point turns from +y
  toward +z as x grows), ``s = −1`` a left-handed one: the sign of ``h_z``
  flips. The paper's "tadpole helical motion" names no handedness.
- ``<planar family>+roll`` — any planar family in a plane rolled about the
  body axis by ``roll`` (rad, from +y toward +z): ``h_y = h cos(roll)``,
  ``h_z = h sin(roll)``. Made on first use of the name (``get_family`` asks
  :func:`rolled_family`); ``lh-cubic+roll`` is registered on import so that
  ``symfish families`` lists one.
- ``nurbs3d-quadratic`` / ``nurbs3d-cubic`` — eq 9 with two-component control
  points, see :func:`symfish.waves.nurbs.register_nurbs3d_family`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import casadi as ca

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.nurbs import register_nurbs3d_family
from symfish.waves.params import FREQUENCY, WAVE_NUMBER
from symfish.waves.registry import (
    Family,
    ParamSpec,
    add_resolver,
    get_family,
    lookup,
    register_family,
)

__all__ = ["ROLL_SUFFIX", "SPATIAL_FAMILIES", "helical", "rolled_family"]

#: A family name ending in this is the planar family before it in a rolled plane.
ROLL_SUFFIX = "+roll"

HANDEDNESS = ParamSpec("handedness", "1", "+1 right-handed helix, -1 left-handed", lo=-1.0, hi=1.0, integer=True)
ROLL = ParamSpec("roll", "rad", "roll of the wave's plane about the body axis, +y toward +z", lo=-math.pi, hi=math.pi)
HELICAL_DEFAULTS = {"c1": 0.002, "c2": 0.00835, "c3": 0.346, "f": 1.1, "handedness": 1.0}


def helical(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> tuple[Any, Any]:
    """(h_y, h_z) = a(x)·(sin φ, −s cos φ), a = c1 x + c2 x² + c3 x³, φ = kx + 2πft."""
    a = p["c1"] * x + p["c2"] * x**2 + p["c3"] * x**3
    phi = p["k"] * x + 2 * math.pi * p["f"] * t
    return a * ca.sin(phi), -p["handedness"] * a * ca.cos(phi)


def _nonzero_handedness(p: Mapping[str, float]) -> list[BadValue]:
    if p["handedness"] in (-1.0, 1.0):
        return []
    return [BadValue("handedness", p["handedness"], "+1 (right-handed) or -1 (left-handed)")]


def rolled_family(base_name: str) -> Family:
    """Register (once) and return ``"<base_name>+roll"``: the planar family in a rolled plane.

    WaveError if the base family is unknown or already 3-D.
    """
    name = base_name + ROLL_SUFFIX
    existing = lookup(name)
    if existing is not None:
        return existing
    base = get_family(base_name)
    if base.is_3d or "roll" in base.param_names:
        raise WaveError(
            f"only a planar family can be rolled: {base_name!r} is 3-D",
            [BadValue("family", name, "<planar family>+roll")],
        )

    def builder(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> tuple[Any, Any]:
        h = base.builder(x, t, p, L)
        return h * ca.cos(p["roll"]), h * ca.sin(p["roll"])

    doc = (
        f"{base_name} in a plane rolled by `roll` (rad) about the body axis: "
        f"h_y = h cos(roll), h_z = h sin(roll).\n\n{base.doc}"
    )
    return register_family(
        name,
        builder,
        (*base.params, ROLL),
        {**base.defaults, "roll": 0.0},
        convention=base.convention,
        doc=doc,
        check=base.check,
        components=2,
        replace=True,
        derived_from=base,
    )


def _resolve_rolled(name: str) -> Family | None:
    if not name.endswith(ROLL_SUFFIX) or name == ROLL_SUFFIX:
        return None
    try:
        get_family(name[: -len(ROLL_SUFFIX)])
    except WaveError:
        return None
    return rolled_family(name[: -len(ROLL_SUFFIX)])


def _register_spatial() -> tuple[str, ...]:
    register_family(
        "helical",
        helical,
        (
            ParamSpec("c1", "1", "linear envelope coefficient"),
            ParamSpec("c2", "1/m", "quadratic envelope coefficient"),
            ParamSpec("c3", "1/m^2", "cubic envelope coefficient"),
            ParamSpec("k", "rad/m", "wave number 2π/λ", lo=0.0, role=WAVE_NUMBER),
            ParamSpec("f", "Hz", "tail-beat frequency", lo=0.0, lo_open=True, role=FREQUENCY),
            HANDEDNESS,
        ),
        HELICAL_DEFAULTS,
        convention="paper",
        doc=helical.__doc__ or "",
        check=_nonzero_handedness,
        replace=True,
        components=2,
    )
    add_resolver(_resolve_rolled)
    rolled_family("lh-cubic")
    register_nurbs3d_family("nurbs3d-quadratic", degree=2, n_points=4, replace=True)
    register_nurbs3d_family("nurbs3d-cubic", degree=3, n_points=5, replace=True)
    return ("helical", "lh-cubic" + ROLL_SUFFIX, "nurbs3d-quadratic", "nurbs3d-cubic")


#: The 3-D families registered on import.
SPATIAL_FAMILIES: tuple[str, ...] = _register_spatial()
