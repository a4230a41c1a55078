"""Gain-scaled copies of a family: ``"<family>*gain"``, h times a ``gain`` (role "gain").

A study that compares families at equal tail amplitude (sweeps, point to
point, ``swim --amplitude``) swims the copy and sets its gain. The copy is
built on the family object it scales (``derived_from``): replacing that family
(``register_family(..., replace=True)``) makes the copy stale, and the next
:func:`scaled_family` or :func:`~symfish.waves.get_family` derives it again from
the new one. Copies are made for the library's own use and stay out of
:func:`~symfish.waves.families`.
"""

from __future__ import annotations

from symfish.waves.params import GAIN, ParamSpec
from symfish.waves.registry import Family, add_resolver, get_family, lookup, register_family

__all__ = ["GAIN_SUFFIX", "scaled_family"]

#: The name of a gain-scaled copy is its family's plus this.
GAIN_SUFFIX = "*gain"
_GAIN = ParamSpec("gain", "1", "tail-amplitude gain on h", role=GAIN)


def scaled_family(family: str) -> str:
    """Register (once per version of ``family``) ``"<family>*gain"`` and return its name."""
    name = family + GAIN_SUFFIX
    if lookup(name) is not None:
        return name
    _derive(get_family(family))
    return name


def _derive(base: Family) -> Family:
    def builder(x, t, p, L):  # noqa: ANN001, ANN202
        h = base.builder(x, t, p, L)
        return tuple(p["gain"] * c for c in h) if base.is_3d else p["gain"] * h

    return register_family(
        base.name + GAIN_SUFFIX,
        builder,
        [*base.params, _GAIN],
        {**base.defaults, "gain": 1.0},
        convention=base.convention,
        doc=f"{base.name} times a gain",
        check=None,
        components=base.components,
        replace=True,
        listed=False,
        derived_from=base,
    )


def _resolve_scaled(name: str) -> Family | None:
    if not name.endswith(GAIN_SUFFIX) or name == GAIN_SUFFIX:
        return None
    scaled_family(name[: -len(GAIN_SUFFIX)])
    return lookup(name)


add_resolver(_resolve_scaled)
