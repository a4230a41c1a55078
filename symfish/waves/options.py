"""The default body wave and a partial wave choice — standard library only.

The command line shows these defaults without loading the wave stage (CasADi);
:mod:`symfish.waves.defaults` completes a choice into a :class:`~symfish.waves.Wave`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

__all__ = ["WaveChoice", "DEFAULT_WAVE"]


@dataclass(frozen=True)
class WaveChoice:
    """A family with some SI parameters and a wavelength in body lengths (for the wave number).

    ``frequency`` names the family's frequency-role parameter: this module is read by the
    command line without the wave stage, so it states the name the registry would give.
    """

    family: str
    params: Mapping[str, float] = field(default_factory=dict, hash=False)
    wavelength_L: float = 0.95
    frequency: str = "f"  #: the family's frequency-role parameter (checked against the registry by a test)

    @property
    def f_hz(self) -> float | None:
        """The tail-beat frequency (Hz) the choice names; None leaves the family's own
        (:func:`symfish.waves.family_defaults`)."""
        return float(self.params[self.frequency]) if self.frequency in self.params else None


#: The default wave (see :mod:`symfish.waves.defaults`): paper lh-cubic, c3 = 0.346, 1.1 Hz, λ = 0.95 L.
DEFAULT_WAVE = WaveChoice("lh-cubic", {"c1": 0.002, "c2": 0.00835, "c3": 0.346, "f": 1.1}, 0.95)
