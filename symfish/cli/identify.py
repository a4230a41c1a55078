"""``symfish identify`` and ``symfish predict``: calibrate a model on marker recordings, predict speeds.

The jobs are :func:`symfish.identify.run.run_identify` and :func:`~symfish.identify.run.run_predict`;
this module parses arguments and prints.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console
from rich.table import Table

from symfish.cli.args import positive_float
from symfish.cli.console import make_console
from symfish.infra.errors import MarkerError

__all__ = ["add_parser", "add_predict_parser", "run", "run_predict_cli", "add_recording_arguments"]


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


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "identify",
        help="fit the hydrodynamic coefficients to marker recordings",
        description="Least squares of the simulated vs measured head track (exact CasADi "
        "Jacobians); writes DIR/<model>-calibrated.toml, identify.json, identify.png.",
    )
    add_recording_arguments(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--fit",
        default=None,
        metavar="NAMES",
        help="comma-separated coefficients to fit (default: every coefficient of the model's water "
        "model, as the calibrated file lists them)",
    )
    p.add_argument(
        "--crossval",
        action="store_true",
        help="instead of one fit: leave-one-out of each candidate term set on the recordings "
        "(three or more); prints term set × recording held out × error, and the selected set",
    )
    p.add_argument(
        "--friction-law",
        default=None,
        metavar="LAW",
        help="skin friction: quadratic (constant Cf, force ∝ U²), laminar (Blasius, Cf ∝ Re^-½, "
        "force ∝ U^1.5), ittc57 or transition (a body's Cf(Re) times its form factor); friction = "
        "the multiple of the law's smooth-plate value; default the model file's",
    )
    return p


def add_predict_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "predict",
        help="swim a model with measured kinematics; measured vs predicted speed",
        description="Replays each recording's body motion on MODEL and compares the cruising "
        "speed (head-marker midpoint along the head axis) with the measured one.",
    )
    add_recording_arguments(p)
    p.add_argument("--json", default=None, metavar="FILE", help="write the table as JSON")
    p.add_argument("--nc", default=None, metavar="FILE", help="write the table as NetCDF (xarray Dataset)")
    p.add_argument("--plot", default=None, metavar="PNG", help="speed vs tail-beat frequency plot")
    return p


def run(args: argparse.Namespace) -> int:
    from symfish.identify.run import run_identify
    from symfish.water.records import coefficient_names

    console = make_console()
    if args.crossval:
        return _run_crossval(args, console)
    fit = None if args.fit is None else tuple(n.strip() for n in args.fit.split(",") if n.strip())
    rep = run_identify(
        args.model,
        args.markers,
        args.fps,
        args.scale,
        args.head,
        args.out,
        fit,
        args.repair,
        progress=console.print,
        friction_law=args.friction_law,
    )
    f = rep.fit
    table = Table(title=f"{rep.model.name}: identified coefficients")
    for col in ("coefficient", "start", "fitted", "std. error"):
        table.add_column(col, justify="right")
    for i, name in enumerate(f.names):
        table.add_row(
            name,
            f"{f.start[list(coefficient_names(rep.model)).index(name)]:.4g}",
            f"{f.values[i]:.4g}",
            f"{f.std_errors[i]:.2g}",
        )
    console.print(table)
    for (file, rms), b in zip(f.residual_rms_m.items(), rep.beats, strict=True):
        console.print(
            f"residual {Path(file).name}: {1000 * rms:.2f} mm RMS; within a beat (measured / simulated): "
            f"yaw {b['yaw_amplitude_measured_deg']:.1f}° / {b['yaw_amplitude_simulated_deg']:.1f}°, "
            f"surge {1000 * b['surge_amplitude_measured_m_s']:.1f} / "
            f"{1000 * b['surge_amplitude_simulated_m_s']:.1f} mm/s; tail tip "
            f"{100 * b['tip_amplitude_ratio']:.1f} % of the fin marker's amplitude, "
            f"{b['tip_phase_deg']:+.1f}°"
        )
    console.print(
        f"{f.rollouts} rollouts, {f.jacobians} Jacobian evaluations, fit {f.seconds:.1f} s "
        f"(+ {rep.build_seconds:.1f} s building the replay)"
    )
    for w in f.warnings:
        console.print(f"[yellow]warning:[/] {w}")
    console.print(f"wrote {rep.calibrated}, {rep.json}, {rep.netcdf}, {rep.plot}")
    return 0


def run_predict_cli(args: argparse.Namespace) -> int:
    from symfish.identify.run import run_predict, write_predictions, write_predictions_netcdf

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


def _run_crossval(args: argparse.Namespace, console: Console) -> int:
    from symfish.identify.crossval import crossval, selected
    from symfish.model import load_model

    results = crossval(load_model(args.model), args.markers, args.fps, args.scale, args.head, progress=console.print)
    files = [h.file for h in results[0].held_out]
    table = Table(title="leave-one-out: error of the held-out recording's speed (%)")
    for col in ("term set", *files, "mean |error| %", "mean |error| mm/s", "fits on a bound", "95 % band covers"):
        table.add_column(col, justify="right")
    for r in results:
        cover = "" if r.band_coverage is None else f"{round(r.band_coverage * len(r.held_out))}/{len(r.held_out)}"
        table.add_row(
            r.term_set.name,
            *(f"{h.error_pct:+.1f}" for h in r.held_out),
            f"{r.mean_abs_error_pct:.1f}",
            f"{1000 * r.mean_abs_error_m_s:.1f}",
            str(r.fits_on_a_bound),
            cover,
        )
    console.print(table)
    console.print(f"selected: {selected(results).term_set.name}")
    return 0
