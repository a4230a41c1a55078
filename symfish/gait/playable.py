"""A body wave the fish's servos can play: the demo's choice of wave.

:func:`playable_wave` takes a (partial) wave choice as ``symfish gait``
does (family, SI parameters, wavelength in body lengths). A wave named by
the user is used as given and checked once. With no choice it starts from
:data:`symfish.waves.DEFAULT_WAVE` (the paper's Lighthill cubic); when the
servo check fails, it scales its amplitude parameters (:func:`amplitude_params`:
every parameter of the default wave but its frequency and wave number, the
Lighthill cubic's envelope coefficients ``c1, c2, c3``) together (same
frequency and wavelength) by ``target_use / use`` of the
most-used limit and checks again, until the check passes: torques and
speeds grow about linearly with the amplitude (taper5: every envelope use
halves, within 2 %, when the amplitude halves; measured).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from symfish.gait.checked import CheckedGait, GaitOptions, checked_gait
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.waves.defaults import wave_for
from symfish.waves.options import DEFAULT_WAVE
from symfish.waves.registry import get_family

__all__ = ["PlayableWave", "playable_wave", "peak_use", "amplitude_params", "TARGET_USE", "MAX_ROUNDS"]

TARGET_USE = 0.9  #: a scaled wave aims its most-used servo limit at this fraction
MAX_ROUNDS = 6  #: scaled checks at most


@dataclass(frozen=True)
class PlayableWave:
    """The wave chosen, its servo check, and by how much the default's amplitude was scaled (1 = not)."""

    checked: CheckedGait
    amplitude_scale: float
    chosen_by_user: bool

    @property
    def wave(self):
        """The :class:`~symfish.waves.Wave` chosen."""
        return self.checked.wave

    def note(self) -> str:
        """What was chosen and why, in one line."""
        if self.chosen_by_user:
            return "the wave given on the command line"
        if self.amplitude_scale == 1.0:
            return "the default wave (its servo check passes)"
        return (
            f"the default wave with its amplitude (c1, c2, c3) scaled by {self.amplitude_scale:.3g}: "
            f"at full amplitude the servos of this fish exceed their limits"
        )


def amplitude_params() -> tuple[str, ...]:
    """The default wave's parameters that set its amplitude: all but its frequency and wave number."""
    fam = get_family(DEFAULT_WAVE.family)
    return tuple(n for n in DEFAULT_WAVE.params if n not in (fam.frequency, fam.wave_number))


def peak_use(cg: CheckedGait) -> float:
    """The largest usage of any limit of any joint (1 = the limit)."""
    return max(j.usage[j.binding] for j in cg.check.joints)


def playable_wave(
    model: FishModel,
    options: GaitOptions | None = None,
    *,
    family: str | None = None,
    params: Mapping[str, float] | None = None,
    wavelength_L: float | None = None,
    f_hz: float | None = None,
    k_rad_m: float | None = None,
    target_use: float = TARGET_USE,
    max_rounds: int = MAX_ROUNDS,
) -> PlayableWave:
    """The wave for ``model``: the user's choice as given, else the default scaled until its servo check passes.

    ``family``/``params``/``wavelength_L``/``f_hz``/``k_rad_m`` as
    :func:`symfish.waves.wave_for`; a choice counts as the user's when it names
    a family other than the default's, any parameter, a frequency or a wave number. GaitError when no scale within
    ``max_rounds`` passes (the last usage is named).
    """
    options = options or GaitOptions()
    user = bool(params) or f_hz is not None or k_rad_m is not None or family not in (None, DEFAULT_WAVE.family)
    wave = wave_for(model.body_length_m, family, params, wavelength_L, f_hz=f_hz, k_rad_m=k_rad_m)
    cg = checked_gait(model, wave, options)
    if user or cg.check.passed:
        return PlayableWave(cg, 1.0, user)
    scale = 1.0
    for _ in range(max_rounds):
        scale *= target_use / peak_use(cg)
        scaled = {n: DEFAULT_WAVE.params[n] * scale for n in amplitude_params()}
        cg = checked_gait(model, wave_for(model.body_length_m, None, scaled, wavelength_L), options)
        if cg.check.passed:
            return PlayableWave(cg, scale, False)
    raise GaitError(
        f"{model.name}: no amplitude of the default wave passes the servo check",
        [
            BadValue(
                "amplitude scale",
                f"{scale:.3g} (peak use {peak_use(cg):.3f})",
                f"a servo check that passes within {max_rounds} scalings",
            )
        ],
    )
