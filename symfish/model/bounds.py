"""Physical bounds of the model schema's quantities, each with the reason it is where it is.

Readers (the model and scenario TOML, the URDF importer) check every number
against one of these, so a finite but absurd value (an origin of 1e300 m) is
an error naming its field instead of an overflow deep inside a computation.
The bounds are generous: they refuse what no fish a symfish model describes
can have, not what is merely unusual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "Bound",
    "POSITION_M",
    "LENGTH_M",
    "MASS_KG",
    "INERTIA_KG_M2",
    "ANGLE_RAD",
    "EFFORT_N_M",
    "SPEED_RAD_S",
    "SWIM_POSITION_M",
    "RESULT_POSITION_M",
    "RESULT_ANGLE_RAD",
]


@dataclass(frozen=True)
class Bound:
    """``lo ≤ value ≤ hi`` in ``unit``, because ``reason``."""

    lo: float
    hi: float
    unit: str
    reason: str

    def holds(self, value: float) -> bool:
        """True for a finite value within the bound."""
        return math.isfinite(value) and self.lo <= value <= self.hi

    def text(self) -> str:
        """What is allowed, in words: ``"finite, in [-100, 100] m (…)"``."""
        return f"finite, in [{self.lo:g}, {self.hi:g}] {self.unit} ({self.reason})"


#: Any point of the model (a COM, a centre, a joint origin) in its link's frame.
POSITION_M = Bound(
    -100.0,
    100.0,
    "m",
    "a link or joint offset of a fish model is at most 100 m, the longest link length the model file allows",
)
#: A length, span or box edge.
LENGTH_M = Bound(0.0, 100.0, "m", "the longest link length the model file allows")
#: A link's mass (the model file's own limit).
MASS_KG = Bound(0.0, 1000.0, "kg", "the heaviest link the model file allows")
#: An inertia component about the COM: a 1000 kg link 100 m long has ≈ 8e5 kg m².
INERTIA_KG_M2 = Bound(-1.0e7, 1.0e7, "kg m^2", "1000 kg at 100 m: the largest the mass and length limits allow")
#: An orientation angle (URDF rpy): two turns either way.
ANGLE_RAD = Bound(-4 * math.pi, 4 * math.pi, "rad", "an angle beyond two turns is a typo")
#: A joint's effort limit (URDF): the importer's stall torque is 2 × effort, at most 100 N m.
EFFORT_N_M = Bound(0.0, 50.0, "N m", "the model's stall torque (≤ 100 N m) is 2 × the effort")
#: A joint's speed limit (URDF): the model's no-load speed limit.
SPEED_RAD_S = Bound(0.0, 100.0, "rad/s", "the fastest no-load servo speed the model file allows")
#: A start or target point of an optimised swim (m, world frame).
SWIM_POSITION_M = Bound(
    -1000.0, 1000.0, "m", "an optimised swim covers at most a few hundred body lengths of the largest fish"
)
#: A position in a saved swim result (m, world frame).
RESULT_POSITION_M = Bound(
    -1.0e4, 1.0e4, "m", "a simulated swim covers at most a few hundred metres; 10 km is a corrupted file"
)
#: A heading in a saved swim result (rad, unwrapped: turning circles add up).
RESULT_ANGLE_RAD = Bound(-1.0e4, 1.0e4, "rad", "1600 turns: more than any saved swim makes")
