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
another (``lh-cubic+roll``: its ``derived_from``) takes its parent's; any other
family its registered defaults. The frequency and wave number are found by
their roles (:mod:`symfish.waves.params`), never by name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.options import DEFAULT_WAVE, WaveChoice
from symfish.waves.params import FREQUENCY, WAVE_NUMBER
from symfish.waves.registry import Family, get_family
from symfish.waves.wave import Wave, make_wave

__all__ = ["WaveChoice", "DEFAULT_WAVE", "family_defaults", "parent_family", "wave_for", "wave_label"]


def parent_family(family: str) -> str | None:
    """The family a derived one is made from (``"lh-cubic"`` for ``"lh-cubic+roll"``), else None."""
    try:
        parent = get_family(family).derived_from
    except WaveError:
        return None
    return None if parent is None else parent.name


def family_defaults(family: str) -> dict[str, float]:
    """The SI parameters a wave of ``family`` takes when none is given.

    The default family takes :data:`DEFAULT_WAVE`'s; a derived family
    (``lh-cubic+roll``) its parent's, plus its own (``roll``); any other
    family its registered defaults (the wave number has none: it comes from a wavelength).
    """
    values = dict(get_family(family).defaults)
    parent = parent_family(family)
    if parent is not None:
        values.update(family_defaults(parent))
    if family == DEFAULT_WAVE.family:
        values.update(DEFAULT_WAVE.params)
    return values


def wave_for(
    body_length_m: float,
    family: str | None = None,
    params: Mapping[str, float] | None = None,
    wavelength_L: float | None = None,
    direction: str = "tailward",
    *,
    f_hz: float | None = None,
    k_rad_m: float | None = None,
) -> Wave:
    """The validated :class:`Wave` of a (partial) choice for a body ``body_length_m`` long.

    ``family`` defaults to the default wave's; ``params`` (SI) override;
    ``f_hz`` sets the family's frequency-role parameter and ``k_rad_m`` its
    wave-number parameter, whatever they are called (WaveError for a family
    without one); ``wavelength_L`` (body lengths) sets the wave number
    ``2π/(λ L)`` when none is given. WaveError (naming the parameter, value and
    range) for a bad value.
    """
    name = family or DEFAULT_WAVE.family
    fam = get_family(name)
    values = family_defaults(name)
    values.update(params or {})
    for role, value in ((FREQUENCY, f_hz), (WAVE_NUMBER, k_rad_m)):
        if value is not None:
            values[_role_param(fam, role, value)] = value
    lam = DEFAULT_WAVE.wavelength_L if wavelength_L is None else wavelength_L
    k = fam.wave_number
    if k is not None and k not in values:
        values[k] = 2 * math.pi / (lam * body_length_m)
    return make_wave(name, L=body_length_m, direction=direction, **values)


def _role_param(fam: Family, role: str, value: float) -> str:
    name = fam.role(role)
    if name is None:
        raise WaveError(
            f"wave family {fam.name!r} has no {role.replace('_', ' ')} parameter",
            [
                BadValue(
                    role,
                    value,
                    f"a family with a {role!r} role; {fam.name} has {', '.join(fam.param_names) or 'no parameters'}",
                )
            ],
        )
    return name


def wave_label(wave: Wave) -> str:
    """``lh-cubic(c1=0.002, ..., f=1.1)``."""
    return f"{wave.family}(" + ", ".join(f"{k}={v:.6g}" for k, v in wave.params.items()) + ")"
