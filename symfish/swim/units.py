"""The units of the swim metrics, stated once, and their two renderings — standard library only.

:data:`METRIC_UNITS` spells each :class:`symfish.studies.free_swim.SwimMetrics` field's
unit in UDUNITS syntax (what NetCDF's ``units`` attribute carries: powers as
``s-1``, factors separated by spaces). :func:`udunits` gives that spelling,
:func:`for_people` the one the command line prints (``m/s``; ``L`` for body
lengths), both from the same entry.
"""

from __future__ import annotations

__all__ = ["METRIC_UNITS", "udunits", "for_people"]

METRIC_UNITS: dict[str, str] = {
    "mean_speed_m_s": "m s-1",
    "stride_L": "body lengths",
    "strouhal": "1",
    "tail_excursion_m": "m",
    "froude_efficiency": "1",
    "froude_efficiency_chain": "1",
    "froude_efficiency_lighthill": "1",
    "mean_servo_power_W": "W",
    "cost_of_transport": "1",
    "path_length_m": "m",
    "deviation_percent": "%",
}
"""Each metric's unit, UDUNITS spelling (``body lengths`` is a count of the body's length)."""

#: names people read shorter
_SHORT = {"body lengths": "L"}


def udunits(metric: str) -> str:
    """The UDUNITS spelling of ``metric``'s unit (KeyError for an unknown metric)."""
    return METRIC_UNITS[metric]


def for_people(metric: str) -> str:
    """``metric``'s unit as people write it: ``m s-1`` → ``m/s``, ``kg m2 s-2`` → ``kg m²/s²``."""
    unit = METRIC_UNITS[metric]
    if unit in _SHORT or unit == "1":
        return _SHORT.get(unit, unit)
    up, down = [], []
    for factor in unit.split():
        symbol = factor.rstrip("-0123456789")
        power = factor[len(symbol) :]
        if power.startswith("-"):
            down.append(symbol + _superscript(power[1:]))
        else:
            up.append(symbol + _superscript(power))
    return " ".join(up or ["1"]) + ("/" + " ".join(down) if down else "")


def _superscript(power: str) -> str:
    return "" if power in ("", "1") else power.translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
