"""Wave parameter specifications: name, SI unit and allowed range."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ParamSpec"]


@dataclass(frozen=True)
class ParamSpec:
    """One wave parameter: name, SI unit, allowed range ``[lo, hi]``.

    ``lo_open``/``hi_open`` make a bound strict; ``integer`` asks for an
    integer value (a float such as 3.0 is accepted).
    """

    name: str
    unit: str = "1"
    doc: str = ""
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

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
