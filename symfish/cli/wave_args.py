"""Options shared by the verbs that take a body wave and a gait (``gait``, ``export``, ``swim``,
``sweep``, ``p2p``, ``demo``): the wave options and the IK / servo-check options, and what they build."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TYPE_CHECKING

from symfish.cli.args import add_model_argument, finite_float, positive_float
from symfish.cli.console import make_console
from symfish.gait.options import ENVELOPES, METHODS
from symfish.infra.errors import BadValue, WaveError
from symfish.waves.options import DEFAULT_WAVE

if TYPE_CHECKING:
    from symfish.gait.checked import CheckedGait, GaitOptions
    from symfish.model.fish import FishModel
    from symfish.waves.wave import Wave

__all__ = [
    "add_wave_arguments",
    "wave_params",
    "wave_from_args",
    "add_gait_arguments",
    "gait_options",
    "solve_checked",
    "gait_progress",
    "MAX_SWIM_S",
    "amplitude",
    "add_swim_gait_arguments",
    "duration_span",
]

_NAMED = ("c1", "c2", "c3")
_D = DEFAULT_WAVE


def add_wave_arguments(p: argparse.ArgumentParser) -> None:
    """The wave options: --wave, --c1/--c2/--c3/--k/--f, --wavelength, --param NAME=VALUE."""
    g = p.add_argument_group(
        "body wave (SI; default: the paper's lh-cubic, c1 = 0.002, c2 = 0.00835, c3 = 0.346, "
        "f = 1.1 Hz, λ = 0.95 L; another family takes its own defaults; `symfish families` "
        "lists them)"
    )
    g.add_argument("--wave", default=_D.family, metavar="FAMILY", help=f"wave family (default {_D.family})")
    g.add_argument("--c1", type=finite_float, help="linear envelope coefficient (1)")
    g.add_argument("--c2", type=finite_float, help="quadratic envelope coefficient (1/m)")
    g.add_argument("--c3", type=finite_float, help="cubic envelope coefficient (1/m²)")
    g.add_argument(
        "--k",
        type=finite_float,
        help="wave number (rad/m: the family's wave-number "
        "parameter, whatever its name); default 2π/(λ·L) with λ from --wavelength, "
        f"i.e. 2π/({_D.wavelength_L:g}·L)",
    )
    g.add_argument(
        "--wavelength",
        type=positive_float,
        default=_D.wavelength_L,
        metavar="LAMBDA",
        help=f"propulsive wavelength λ (body lengths) for k; default {_D.wavelength_L:g}",
    )
    g.add_argument(
        "--f",
        type=finite_float,
        help=f"tail-beat frequency (Hz: the family's frequency parameter, whatever its name; default {_D.f_hz:g})",
    )
    g.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other family parameter (repeatable), e.g. --param N=3",
    )


def _parse_param(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise WaveError(
            "cannot read a --param option", [BadValue("--param", text, "NAME=VALUE with a number, e.g. N=3")]
        ) from None


def wave_params(args: argparse.Namespace) -> dict[str, float]:
    """The parameters the options name (``--param`` first, the named options override);
    ``--f`` and ``--k`` set roles, not names (:func:`wave_from_args`)."""
    params = dict(_parse_param(text) for text in args.param)
    params.update({n: getattr(args, n) for n in _NAMED if getattr(args, n) is not None})
    return params


def wave_from_args(args: argparse.Namespace, model: FishModel) -> Wave:
    """The validated :class:`Wave` the options describe, for ``model``'s body length.

    Missing parameters are completed by :func:`symfish.waves.wave_for` (the
    default wave's for its family, the family defaults otherwise). Unknown
    names and bad values are WaveErrors naming the parameter, value and range.
    """
    from symfish.waves.defaults import wave_for

    return wave_for(model.body_length_m, args.wave, wave_params(args), args.wavelength, f_hz=args.f, k_rad_m=args.k)


def add_gait_arguments(p: argparse.ArgumentParser, rate_hz: float, rate_help: str) -> None:
    """MODEL, the wave options, and the IK / servo-check options shared by gait and export."""

    add_model_argument(p)
    add_wave_arguments(p)
    g = p.add_argument_group("gait and servo check")
    g.add_argument("--rate", type=positive_float, default=rate_hz, help=f"{rate_help} (Hz, default {rate_hz:g})")
    g.add_argument(
        "--method",
        choices=METHODS,
        default="qp",
        help="qp: fit with joint-angle and speed limits (default); closed-form: unconstrained fit",
    )
    g.add_argument(
        "--envelope",
        choices=ENVELOPES,
        default="torque-speed",
        help="servo limit: DC-motor torque–speed line (default) or flat torque limit",
    )
    g.add_argument(
        "--speed",
        type=finite_float,
        default=0.0,
        metavar="U",
        help="forward speed of the head's path for the torques (m/s, default 0)",
    )


def gait_options(args: argparse.Namespace, rate_hz: float) -> GaitOptions:
    """The :class:`GaitOptions` of the parsed options, sampled at ``rate_hz``."""
    from symfish.gait.checked import GaitOptions

    return GaitOptions(rate_hz=rate_hz, method=args.method, envelope=args.envelope, forward_speed_m_s=args.speed)


def solve_checked(
    args: argparse.Namespace, rate_hz: float, periods: float, progress: Callable[[str], None] | None = None
) -> CheckedGait:
    """Model → wave → gait → torques → servo check, from the parsed options.

    ``progress`` gets the gait fit's progress lines (see :func:`solve_gait`).
    """
    from symfish.gait.checked import checked_gait
    from symfish.model.read import load_model

    model = load_model(args.model)
    return checked_gait(model, wave_from_args(args, model), gait_options(args, rate_hz), periods, progress=progress)


def gait_progress() -> Callable[[str], None]:
    """Plain ``gait: …`` progress lines on stderr (a terminal or not)."""
    status = make_console(stderr=True)
    return lambda line: status.print(f"gait: {line}", markup=False, highlight=False)


#: the longest swim `symfish swim` swims looking for steady swimming (s)
MAX_SWIM_S = 120.0


def amplitude(text: str) -> float | None:
    """``--amplitude`` value: a tail amplitude in body lengths, or ``none``."""
    if text.strip().lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number or 'none'") from None
    if not 0 < value <= 0.5:
        raise argparse.ArgumentTypeError(f"{text!r}: a tail amplitude must be in (0, 0.5] body lengths")
    return value


def add_swim_gait_arguments(
    p: argparse.ArgumentParser, frequency: bool = True, *, amplitude_default: float | None
) -> None:
    """MODEL / --model, --f, --wavelength, --amplitude (the gait the swim studies share)."""

    add_model_argument(p)
    if frequency:
        p.add_argument(
            "--f",
            type=positive_float,
            default=DEFAULT_WAVE.f_hz,
            help=f"tail-beat frequency (Hz, default {DEFAULT_WAVE.f_hz:g})",
        )
        p.add_argument(
            "--wavelength",
            type=positive_float,
            default=DEFAULT_WAVE.wavelength_L,
            metavar="LAMBDA",
            help=f"propulsive wavelength (body lengths, k = 2π/(λL); default {DEFAULT_WAVE.wavelength_L:g})",
        )
    shown = "none" if amplitude_default is None else f"{amplitude_default:g}"
    p.add_argument(
        "--amplitude",
        type=amplitude,
        default=amplitude_default,
        metavar="A",
        help="tail amplitude (body lengths): the envelope is scaled to it; 'none' "
        f"keeps the wave's own coefficients (default {shown})",
    )


def duration_span(lo: float, hi: float) -> str:
    """``"2–30 s"``, or ``"2 s"`` when both are equal."""
    return f"{lo:g} s" if lo == hi else f"{lo:g}–{hi:g} s"
