"""Argument types for the CLI: reject NaN, inf and out-of-range numbers at parse time."""

from __future__ import annotations

import argparse
import math

__all__ = [
    "finite_float",
    "positive_float",
    "positive_int",
    "nonnegative_int",
    "add_result_arguments",
    "result_formats",
    "add_model_argument",
    "resolve_model",
]


def finite_float(text: str) -> float:
    """A finite real number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def _int_at_least(text: str, lo: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < lo:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= {lo}")
    return value


def positive_int(text: str) -> int:
    """An integer ≥ 1."""
    return _int_at_least(text, 1)


def nonnegative_int(text: str) -> int:
    """An integer ≥ 0."""
    return _int_at_least(text, 0)


#: ``--format`` choices → the table formats written (CSV stays the default)
_FORMATS = {"csv": ("csv",), "nc": ("nc",), "both": ("csv", "nc")}


def add_result_arguments(p: argparse.ArgumentParser, animate: bool = False) -> None:
    """``--format csv|nc|both`` (and ``--animate``) for a study's output folder."""
    p.add_argument(
        "--format",
        choices=tuple(_FORMATS),
        default="csv",
        dest="result_format",
        help="tables as CSV (default), NetCDF (xarray Dataset with units and provenance) or both",
    )
    if animate:
        p.add_argument(
            "--animate",
            action="store_true",
            help="also write an animation of the swim (GIF; the p2p study's shortest path)",
        )


def result_formats(args: argparse.Namespace) -> tuple[str, ...]:
    """The formats ``--format`` asks for."""
    return _FORMATS[args.result_format]


def add_model_argument(p: argparse.ArgumentParser, default: str = "paper_fish") -> None:
    """The model, the same way on every verb: ``symfish VERB MODEL`` or ``--model MODEL``.

    :func:`resolve_model` (called by :func:`symfish.cli.main`) merges the two
    spellings into ``args.model``.
    """
    p.add_argument(
        "model",
        nargs="?",
        default=None,
        metavar="MODEL",
        help=f"model file (TOML) or bundled model name (default {default})",
    )
    p.add_argument("--model", dest="model_option", metavar="MODEL", default=None, help="the same, as an option")
    p.set_defaults(_model_default=default)


def resolve_model(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    """Set ``args.model`` from the positional MODEL or ``--model`` (an error if they differ)."""
    if not hasattr(args, "_model_default"):
        return
    given = [m for m in (args.model, args.model_option) if m is not None]
    if len(set(given)) > 1:
        parser.error(f"two models given: {given[0]!r} and --model {given[1]!r}")
    args.model = given[0] if given else args._model_default
