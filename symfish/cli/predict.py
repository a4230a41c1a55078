"""``symfish predict``: swim a model with each recording's measured kinematics; measured vs predicted speed.

The job is :func:`symfish.identify.prediction.run_predict`; this module parses arguments and prints.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from symfish.cli.console import make_console
from symfish.cli.recordings import add_recording_arguments
from symfish.cli.verbs import SUMMARIES

if TYPE_CHECKING:
    pass

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "predict",
        help=SUMMARIES["predict"],
        description="Replays each recording's body motion on MODEL and compares the cruising "
        "speed (head-marker midpoint along the head axis) with the measured one.",
    )
    add_recording_arguments(p)
    p.add_argument("--json", default=None, metavar="FILE", help="write the table as JSON")
    p.add_argument("--nc", default=None, metavar="FILE", help="write the table as NetCDF (xarray Dataset)")
    p.add_argument("--plot", default=None, metavar="PNG", help="speed vs tail-beat frequency plot")
    return p


def run(args: argparse.Namespace) -> int:
    from rich.table import Table  # rich: loaded when a table is printed, not by --help

    from symfish.identify.prediction import run_predict, write_predictions, write_predictions_netcdf

    console = make_console()
    preds = run_predict(
        args.model, args.markers, args.fps, args.scale, args.head, args.plot, args.repair, progress=console.print
    )
    table = Table(title="measured vs predicted cruising speed")
    for col in ("recording", "tail beat (Hz)", "measured (m/s)", "predicted (m/s)", "95 % band (m/s)", "error (%)"):
        table.add_column(col, justify="right")
    for p in preds:
        band = (
            "–"
            if p.predicted_speed_low_m_s is None
            else f"{p.predicted_speed_low_m_s:.4f}–{p.predicted_speed_high_m_s:.4f}"
        )
        table.add_row(
            Path(p.file).name,
            f"{p.tail_beat_hz:.3f}",
            f"{p.measured_speed_m_s:.4f}",
            f"{p.predicted_speed_m_s:.4f}",
            band,
            f"{p.error_pct:+.1f}",
        )
    console.print(table)
    if preds and preds[0].predicted_speed_low_m_s is None:
        console.print(
            "no 95 % bands: the model file records no calibration covariance (calibrate it with `symfish identify`)"
        )
    if args.json:
        console.print(f"wrote {write_predictions(preds, args.json)}")
    if args.nc:
        console.print(f"wrote {write_predictions_netcdf(args.model, preds, args.nc)}")
    if args.plot:
        console.print(f"wrote {args.plot}")
    return 0
