"""The one default body wave of symfish, and how a partial wave choice is completed.

:data:`DEFAULT_WAVE` is what ``symfish gait``, ``export``, ``swim``, ``sweep``,
``p2p`` and the demo swim when no wave is named: the paper's Lighthill cubic
(SPEC §4, eq 8) with its published coefficients ``c1 = 0.002``,
``c2 = 0.00835`` and the larger published ``c3 = 0.346`` (1/m²), at
``f = 1.1`` Hz and a propulsive wavelength of 0.95 body lengths
(``k = 2π/(0.95 L)``). On the 0.45 m paper fish the tail swings ±3.4 cm
(0.076 L) and the servo check passes with the tail servo at 48 % of its
torque–speed envelope; with the smaller published ``c3 = 0.01`` the tail
would move ±3.5 mm (0.008 L), which barely swims.

The coefficients are in metres (the paper's units), so a longer fish gets a
larger tail excursion: ±4.6 cm (0.093 L) on a 0.50 m fish.

:func:`wave_for` completes a choice: a parameter given wins; otherwise
``k`` comes from the wavelength (default 0.95 L) and, for the default
family, the other parameters from :data:`DEFAULT_WAVE`; a family derived from
another (``lh-cubic+roll``) takes its parent's; any other family its
registered defaults.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from symfish.errors import WaveError
from symfish.waves.options import DEFAULT_WAVE, WaveChoice
from symfish.waves.registry import get_family
from symfish.waves.wave import Wave, make_wave

__all__ = ["WaveChoice", "DEFAULT_WAVE", "family_defaults", "parent_family", "wave_for", "wave_label",
           "DERIVED_SEPARATORS"]


#: How a derived family's name joins its parent's and its own part: ``lh-cubic+roll``, ``lh-cubic*gain``.
DERIVED_SEPARATORS = ("+", "*")


def parent_family(family: str) -> str | None:
    """The family a derived one is made from (``"lh-cubic"`` for ``"lh-cubic+roll"``), else None."""
    cut = max(family.rfind(sep) for sep in DERIVED_SEPARATORS)
    if cut <= 0:
        return None
    try:
        get_family(family[:cut])
    except WaveError:
        return None
    return family[:cut]


def family_defaults(family: str) -> dict[str, float]:
    """The SI parameters a wave of ``family`` takes when none is given.

    The default family takes :data:`DEFAULT_WAVE`'s; a derived family
    (``lh-cubic+roll``) its parent's, plus its own (``roll``); any other
    family its registered defaults (``k`` has none: it comes from a wavelength).
    """
    values = dict(get_family(family).defaults)
    parent = parent_family(family)
    if parent is not None:
        values.update(family_defaults(parent))
    if family == DEFAULT_WAVE.family:
        values.update(DEFAULT_WAVE.params)
    return values


def wave_for(body_length_m: float, family: str | None = None,
             params: Mapping[str, float] | None = None, wavelength_L: float | None = None,
             direction: str = "tailward") -> Wave:
    """The validated :class:`Wave` of a (partial) choice for a body ``body_length_m`` long.

    ``family`` defaults to the default wave's; ``params`` (SI) override;
    ``wavelength_L`` (body lengths) sets ``k = 2π/(λ L)`` when the family has
    ``k`` and no ``k`` is given. WaveError (naming the parameter, value and
    range) for a bad value.
    """
    name = family or DEFAULT_WAVE.family
    fam = get_family(name)
    values = family_defaults(name)
    values.update(params or {})
    lam = DEFAULT_WAVE.wavelength_L if wavelength_L is None else wavelength_L
    if "k" in fam.param_names and "k" not in values:
        values["k"] = 2 * math.pi / (lam * body_length_m)
    return make_wave(name, L=body_length_m, direction=direction, **values)


def wave_label(wave: Wave) -> str:
    """``lh-cubic(c1=0.002, ..., f=1.1)``."""
    return f"{wave.family}(" + ", ".join(f"{k}={v:.6g}" for k, v in wave.params.items()) + ")"
