"""From a model name and a swimming wave to a built swimmer (cached per process).

A :class:`SwimWave` names a wave family and the swimming parameters a study
varies: tail-beat frequency ``f_hz``, propulsive wavelength ``wavelength_L``
(in body lengths, ``k = 2π/(λ L)``) — the family's frequency and wave-number
roles (:mod:`symfish.waves.params`), whatever its parameters are called — and the tail amplitude. Its defaults are
:data:`symfish.waves.DEFAULT_WAVE` as given (what ``symfish swim`` swims
without wave options); the family's other parameters are
:func:`symfish.waves.family_defaults`, the rule every verb uses. (It is the wave a
swim runs, not :class:`symfish.gait.Gait`, the sampled joint trajectories the
gait stage solves from a wave.) With
``tail_amplitude_L`` set, the family's envelope (its published coefficients,
SPEC §4) is scaled by a gain so the peak tail excursion over the first two
beats is ``tail_amplitude_L · L`` — the way every family is compared at equal
tail amplitude; ``None`` keeps the family's own coefficients (in metres, the
paper's c1 = 0.002, c2 = 0.00835 give a 2.6 mm tail amplitude on a 0.45 m
fish, which barely swims).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from symfish.compile.functions import compile_dynamics
from symfish.compile.functionset import Dynamics
from symfish.derive.dynamics import derive_dynamics
from symfish.infra.caches import Memo
from symfish.model.fish import FishModel
from symfish.model.read import load_model
from symfish.swim.compose import compose_swim
from symfish.swim.control import HeadingController
from symfish.swim.motion import ramped, scaled_family, tail_amplitude, wave_joint_motion
from symfish.swim.servo import ServoModel
from symfish.swim.spec import SwimSpec
from symfish.swim.swimmer import SwimSystem
from symfish.waves import DEFAULT_WAVE, FREQUENCY, family_defaults, family_key, get_family

__all__ = ["SwimWave", "Fish", "build_fish", "swim_model", "wave_params"]

_FISH: Memo[Fish] = Memo("swimmers", 32)  #: per (model, family, mode, controller, ...)
_DYN: Memo[tuple[FishModel, Dynamics]] = Memo("swim models", 16)  #: per model name or file hash


@dataclass(frozen=True)
class SwimWave:
    """A body wave to swim: family, f (Hz), λ (body lengths), tail amplitude (body lengths).

    The defaults are :data:`symfish.waves.DEFAULT_WAVE`, unscaled
    (``tail_amplitude_L=None``: the family's envelope as given).
    ``params`` overrides the family's other parameters (SI, completed by
    :func:`symfish.waves.family_defaults`); ``ramp_s`` the smooth start (s).
    """

    family: str = DEFAULT_WAVE.family
    f_hz: float = DEFAULT_WAVE.f_hz
    wavelength_L: float = DEFAULT_WAVE.wavelength_L
    tail_amplitude_L: float | None = None
    params: Mapping[str, float] = field(default_factory=dict, hash=False)
    direction: str = "tailward"
    ramp_s: float = 0.5


@dataclass(frozen=True)
class Fish:
    """A model with its compiled dynamics and a built swimmer for one family and mode."""

    model: FishModel
    dyn: Dynamics
    system: SwimSystem
    family: str  # the registered (gain-scaled) family actually simulated


def swim_model(name: str | FishModel) -> tuple[FishModel, Dynamics]:
    """The model (a bundled name, a file or a FishModel) and its compiled dynamics (cached)."""
    return _model(name)


def _model(name: str | FishModel) -> tuple[FishModel, Dynamics]:
    if isinstance(name, FishModel):
        return _DYN.get(name.sha256 or name.name, lambda: (name, compile_dynamics(derive_dynamics(name))))

    def build() -> tuple[FishModel, Dynamics]:
        model = load_model(name)
        return model, compile_dynamics(derive_dynamics(model))

    return _DYN.get(name, build)


def build_fish(
    model: str | FishModel = "paper_fish",
    family: str = DEFAULT_WAVE.family,
    *,
    mode: str = "torque",
    controller: HeadingController | None = None,
    direction: str = "tailward",
    ramp_s: float = 0.5,
    method: str = "chord",
    servo: ServoModel | None = None,
) -> Fish:
    """Build (or reuse) the swimmer of ``family`` in ``mode`` ("torque" or "prescribed").

    Swimmers are cached by the family's identity (:func:`symfish.waves.family_key`):
    registering the family again builds a new one.
    """
    m, dyn = _model(model)
    key = (m.sha256 or m.name, family_key(family), mode, controller, direction, ramp_s, method, servo)

    def build() -> Fish:
        scaled = scaled_family(family)
        motion = ramped(wave_joint_motion(m, scaled, direction, method=method), ramp_s)
        spec = SwimSpec(
            m,
            dyn,
            motion,
            mode=mode,
            controller=controller,
            servo=servo,
            family=family,
            ramp_s=ramp_s,
            frequency_index=get_family(scaled).role_index(FREQUENCY),
        )
        system = compose_swim(spec)
        return Fish(m, dyn, system, scaled)

    return _FISH.get(key, build)


def wave_params(model: FishModel, wave: SwimWave) -> np.ndarray:
    """The scaled family's parameter vector for ``wave``, in its ``param_names`` order.

    ``f_hz`` and ``wavelength_L`` set the family's frequency and wave-number
    roles (whatever the parameters are called); the gain role holds the
    tail-amplitude gain.
    """
    fam = get_family(wave.family)
    scaled = get_family(scaled_family(wave.family))
    L = model.body_length_m
    values = {**family_defaults(wave.family), **dict(wave.params)}
    if fam.frequency is not None:
        values[fam.frequency] = wave.f_hz
    if fam.wave_number is not None:
        values[fam.wave_number] = 2 * math.pi / (wave.wavelength_L * L)
    gain = 1.0
    if wave.tail_amplitude_L is not None:
        shape = {k: v for k, v in values.items() if k in fam.param_names}
        if fam.frequency is not None:
            shape[fam.frequency] = max(wave.f_hz, 0.5)  # amplitude, not timing
        peak = tail_amplitude(wave.family, shape, L)
        gain = wave.tail_amplitude_L * L / peak if peak > 0 else 0.0
    values[scaled.gain or "gain"] = gain
    return np.array([values[n] for n in scaled.param_names], dtype=float)
