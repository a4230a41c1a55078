"""``symfish gait MODEL --wave FAMILY ...``: body wave → gait → torques → servo check + plots.

Also home of the wave options that ``symfish export`` shares
(:func:`add_wave_arguments`, :func:`wave_from_args`) and of the one call
both verbs make to go from options to a checked gait (:func:`solve_checked`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console

from symfish.cli.args import add_model_argument, finite_float, positive_float
from symfish.cli.console import make_console
from symfish.cli.progress import step
from symfish.gait.options import ENVELOPES, METHODS
from symfish.infra.errors import BadValue, WaveError
from symfish.waves.options import DEFAULT_WAVE

if TYPE_CHECKING:
    from symfish.gait import CheckedGait, GaitOptions
    from symfish.model import FishModel
    from symfish.waves import Wave

__all__ = [
    "add_parser",
    "run",
    "add_wave_arguments",
    "add_gait_arguments",
    "wave_from_args",
    "solve_checked",
    "gait_progress",
    "print_check",
    "gait_options",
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
    from symfish.waves import wave_for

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
    from symfish.gait import GaitOptions

    return GaitOptions(rate_hz=rate_hz, method=args.method, envelope=args.envelope, forward_speed_m_s=args.speed)


def solve_checked(
    args: argparse.Namespace, rate_hz: float, periods: float, progress: Callable[[str], None] | None = None
) -> CheckedGait:
    """Model → wave → gait → torques → servo check, from the parsed options.

    ``progress`` gets the gait fit's progress lines (see :func:`solve_gait`).
    """
    from symfish.gait import checked_gait
    from symfish.model import load_model

    model = load_model(args.model)
    return checked_gait(model, wave_from_args(args, model), gait_options(args, rate_hz), periods, progress=progress)


def gait_progress() -> Callable[[str], None]:
    """Plain ``gait: …`` progress lines on stderr (a terminal or not)."""
    status = make_console(stderr=True)
    return lambda line: status.print(f"gait: {line}", markup=False, highlight=False)


def print_check(console: Console, cg: CheckedGait) -> None:
    """The gait summary, its fit residual and the servo-check report."""
    from symfish.waves import wave_label

    g = cg.gait
    console.print(f"[bold]{cg.model.name}[/]: {wave_label(cg.wave)}", highlight=False, soft_wrap=True)
    console.print(
        f"gait: {g.n_samples} samples over {g.duration_s:.4g} s at {g.rate_hz:.6g} Hz "
        f"({g.method}{', periodic' if g.periodic else ''}); fit residual max "
        f"{1e3 * g.max_residual_m:.3f} mm, mean {1e3 * float(g.residual_m.mean()):.3f} mm"
        + ("; a joint limit was active in the IK" if g.any_limit_active else ""),
        highlight=False,
        soft_wrap=True,
    )
    head, _, table = cg.check.report().partition("\n")
    style = "bold green" if cg.check.passed else "bold red"
    console.print(head, style=style, highlight=False, soft_wrap=True)
    console.print(table, markup=False, highlight=False, soft_wrap=True)


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "gait",
        help="body wave → joint trajectories, torques and servo check, with plots",
        description="Fit the model's chain to a body wave, compute the servo torques and check "
        "them against the servo limits. Exit status 1 when the servo check fails.",
    )
    add_gait_arguments(p, rate_hz=1000.0, rate_help="gait sample rate")
    p.add_argument("--periods", type=positive_float, default=1.0, help="tail-beat periods (default 1)")
    p.add_argument("--out", default="gait-output", metavar="DIR", help="folder for the plots (default gait-output)")
    return p


def run(args: argparse.Namespace) -> int:
    from symfish.gait.plots import plot_gait

    console = make_console()
    with step(console, f"gait of {args.model} ({args.wave}), torques and servo check"):
        cg = solve_checked(args, args.rate, args.periods, progress=gait_progress())
    print_check(console, cg)
    paths = plot_gait(cg.model, cg.wave, cg.gait, cg.torques, Path(args.out), cg.check.envelope)
    console.print("plots: " + ", ".join(str(p) for p in paths), highlight=False, soft_wrap=True)
    return 0 if cg.check.passed else 1
