"""The recording options shared by ``identify`` and ``predict`` (marker files, frame rate, scale, head markers)."""

from __future__ import annotations

import argparse

from symfish.cli.args import positive_float
from symfish.infra.errors import MarkerError

__all__ = [
    "add_recording_arguments",
]


def _arg(parser: str):  # symfish.markers.read.<parser>, called on the option's text; MarkerError → argparse
    def convert(text: str):
        from symfish.markers import read  # NumPy: loaded only when the option is given

        try:
            return getattr(read, parser)(text)
        except MarkerError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return convert


def add_recording_arguments(p: argparse.ArgumentParser) -> None:
    """MODEL, --markers (one or more files; repeatable), --fps, --scale, --head, --repair."""
    p.add_argument("model", help="model file or bundled name (e.g. srl_tendon_fish)")
    p.add_argument(
        "--markers",
        action="extend",
        nargs="+",
        required=True,
        metavar="CSV",
        help="tracker CSV (frames × x0,y0,x1,y1,…); several recordings as --markers A.csv B.csv "
        "or --markers A.csv --markers B.csv",
    )
    p.add_argument("--fps", type=positive_float, required=True, help="frame rate (frames/s)")
    p.add_argument(
        "--scale",
        type=_arg("parse_scale"),
        default=None,
        metavar="I,J=METRES",
        help="markers I and J are METRES apart (files in pixels); omit for files in metres",
    )
    p.add_argument(
        "--head",
        type=_arg("parse_pair"),
        default=(0, 1),
        metavar="FRONT,REAR",
        help="the head's front (nose) and rear markers (default 0,1)",
    )
    p.add_argument(
        "--repair",
        action="store_true",
        help="interpolate lost or jumping markers (counts reported) instead of refusing the file",
    )
