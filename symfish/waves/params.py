"""Wave parameter specifications: name, SI unit, allowed range and role.

A *role* says what a parameter means to the stages after the wave (gait,
swim, sweep, optimiser, export, report), so none of them reads meaning into a
parameter's name: :data:`FREQUENCY` (the tail-beat frequency, Hz: a period is
``1/f``; ``--f`` and a sweep's frequency axis set it), :data:`WAVE_NUMBER`
(rad/m: ``k = 2π/(λ L)`` from a wavelength; ``--k``/``--wavelength`` set it),
:data:`AMPLITUDE` (a scale ``h`` is proportional to, any unit) and :data:`GAIN`
(the dimensionless factor on ``h`` that :func:`symfish.swim.motion.scaled_family`
adds to reach a tail amplitude). A family has at most one parameter per role.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from symfish.infra.errors import BadValue

__all__ = ["ParamSpec", "assign_roles", "FREQUENCY", "WAVE_NUMBER", "AMPLITUDE", "GAIN", "ROLE_UNITS"]

FREQUENCY = "frequency"
WAVE_NUMBER = "wave_number"
AMPLITUDE = "amplitude"
GAIN = "gain"
#: Each role and the unit its parameter must have (None: any unit).
ROLE_UNITS: dict[str, str | None] = {FREQUENCY: "Hz", WAVE_NUMBER: "rad/m", AMPLITUDE: None, GAIN: "1"}


@dataclass(frozen=True)
class ParamSpec:
    """One wave parameter: name, SI unit, allowed range ``[lo, hi]``.

    ``lo_open``/``hi_open`` make a bound strict; ``integer`` asks for an
    integer value (a float such as 3.0 is accepted); ``role`` one of
    :data:`ROLE_UNITS` (module docstring) or None.
    """

    name: str
    unit: str = "1"
    doc: str = ""
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False
    role: str | None = None

    def allowed(self) -> str:
        """Human-readable range, e.g. ``'finite number > 0 (Hz)'``."""
        parts = ["integer" if self.integer else "finite number"]
        if self.lo > -math.inf:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi < math.inf:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        return " ".join(parts) + f" ({self.unit})"

    def check(self, value: Any) -> bool:
        """True when ``value`` is an allowed number."""
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            return False
        v = float(value)
        if not math.isfinite(v) or (self.integer and v != round(v)):
            return False
        if v < self.lo or (self.lo_open and v == self.lo):
            return False
        return not (v > self.hi or (self.hi_open and v == self.hi))


def assign_roles(
    specs: tuple[ParamSpec, ...], roles: Mapping[str, str] | None
) -> tuple[tuple[ParamSpec, ...], list[BadValue]]:
    """``specs`` with ``roles`` (role → parameter name) applied, and what is wrong with them.

    A parameter given a role whose unit is fixed and that has the default
    unit ``"1"`` takes the role's unit (``"omega"`` as frequency is in Hz).
    Problems: an unknown role, a role naming no parameter, a parameter with
    two roles, a role held by two parameters, a unit other than the role's.
    """
    roles = dict(roles or {})
    names = {s.name for s in specs}
    probs = [BadValue("roles", role, f"one of {', '.join(ROLE_UNITS)}") for role in roles if role not in ROLE_UNITS]
    probs += [
        BadValue(f"roles.{role}", name, "a parameter of the family")
        for role, name in roles.items()
        if role in ROLE_UNITS and name not in names
    ]
    out = []
    for spec in specs:
        given = {r for r, n in roles.items() if n == spec.name and r in ROLE_UNITS} | (
            {spec.role} if spec.role else set()
        )
        if len(given) > 1:
            probs.append(BadValue(f"{spec.name}.role", sorted(given), "one role per parameter"))
        elif given:
            role = given.pop()
            unit = ROLE_UNITS.get(role)
            out.append(replace(spec, role=role, unit=unit if unit and spec.unit == "1" else spec.unit))
            continue
        out.append(spec)
    held: dict[str, str] = {}
    for spec in out:
        if spec.role is None:
            continue
        if spec.role not in ROLE_UNITS:
            probs.append(BadValue(f"{spec.name}.role", spec.role, f"one of {', '.join(ROLE_UNITS)}"))
        elif spec.role in held:
            probs.append(BadValue(f"{spec.name}.role", spec.role, f"held by {held[spec.role]!r} already"))
        elif ROLE_UNITS[spec.role] not in (None, spec.unit):
            probs.append(
                BadValue(f"{spec.name}.unit", spec.unit, f"{ROLE_UNITS[spec.role]} (the unit of the {spec.role} role)")
            )
        held.setdefault(spec.role or "", spec.name)
    return tuple(out), probs
