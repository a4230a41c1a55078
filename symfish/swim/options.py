"""The swim stage's named choices and the point-to-point study's settings — standard library
only, so the command line shows them without loading the stage."""

from __future__ import annotations

from dataclasses import dataclass

from symfish.waves.options import DEFAULT_WAVE

__all__ = ["SweepSpec", "MODES", "MAX_TIME_S", "BASELINE", "TAIL_AMPLITUDE_L", "p2p_families"]

#: how the joints move: ``prescribed`` (exactly the wave) or ``torque`` (servo-driven, saturating)
MODES = ("prescribed", "torque")
#: The longest point-to-point swim (s); longer ones are refused before any swim.
MAX_TIME_S = 600.0
#: the family the point-to-point study's performance index compares against
BASELINE = "oscillating-sine"
#: every family's tail amplitude in the point-to-point study (body lengths, SPEC §8)
TAIL_AMPLITUDE_L = 0.1


def p2p_families() -> tuple[str, ...]:
    """The families of the point-to-point study (SPEC §6), from the registry: every listed planar
    family with a frequency that is not kept out of the studies (``study=False``), in
    registration order — the built-in ones are the paper's eleven, and a family registered
    later enters too. (Loads the wave stage.)"""

    from symfish.waves import families, get_family

    chosen = (get_family(name) for name in families())
    return tuple(f.name for f in chosen if f.study and not f.is_3d and f.frequency is not None)


def __getattr__(name: str) -> tuple[str, ...]:
    if name == "P2P_FAMILIES":  # the old constant: derived when read
        return p2p_families()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class SweepSpec:
    """What every grid point shares: model, family, envelope, swim length (s), step (s).

    Each swim lasts ``duration_s`` and, until it is steady, further ``duration_s`` at a
    time up to ``max_duration_s`` (:mod:`symfish.studies.ore_cells`); ``measure_s`` is the
    window of a swim the rule cannot measure (shorter than its two windows, or f = 0).
    """

    model: str = "paper_fish"
    family: str = DEFAULT_WAVE.family
    params: tuple[tuple[str, float], ...] = tuple(
        (k, v) for k, v in DEFAULT_WAVE.params.items() if k != DEFAULT_WAVE.frequency
    )
    tail_amplitude_L: float | None = None
    duration_s: float = 10.0
    max_duration_s: float = 30.0
    measure_s: float = 4.0
    dt_s: float = 0.01
    output_dt_s: float = 0.1
    chunk: int = 50
    #: ``"auto"``: the step from the model (:func:`symfish.swim.step_choice.choose_step`); ``"rk4"``: never
    #: the Rosenbrock-W step
    method: str = "auto"
