"""``symfish identify``: calibrate a model on marker recordings (``symfish predict`` is :mod:`symfish.cli.predict`).

The jobs are :func:`symfish.identify.run.run_identify` and :func:`~symfish.identify.prediction.run_predict`;
this module parses arguments and prints.
"""

from __future__ import annotations

import argparse
import atexit
import gc
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from symfish.cli.console import make_console
from symfish.cli.recordings import add_recording_arguments
from symfish.cli.verbs import SUMMARIES

# Loaded when the verb is chosen, before its arguments are read (which loads NumPy): the process's
# NumPy then starts a one-thread OpenBLAS (unless OPENBLAS_NUM_THREADS is set), with no pool of
# native threads, so identify.png's process may fork (symfish.identify.page.can_fork); the fit's
# matrices are small
if "numpy" not in sys.modules:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

if TYPE_CHECKING:
    from rich.console import Console

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "identify",
        help=SUMMARIES["identify"],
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


@contextmanager
def _uncollected() -> Iterator[None]:
    """The job without the cyclic garbage collector (its state restored after), and, at the
    process's exit, every object frozen (``gc.freeze``) so the interpreter's teardown does not
    traverse them. A warm identify allocates ~120 000 tracked objects, most of them the imports'
    (modules, classes, functions: alive until exit anyway) and makes little cyclic garbage; the
    collector's passes over them (two full ones during the imports) and the teardown's
    (clearing ~1 000 modules, then collecting) are work the job does not need.

    The young objects (what the job allocated, and any others still young) are handed to the
    oldest generation as the collector is switched back on (``gc.freeze`` then ``gc.unfreeze``: two
    list splices), not left in the youngest, whose first collection after it would traverse all of
    them (~170 000 objects); garbage among them is collected with the oldest generation. Not when
    objects were frozen before (``gc.get_freeze_count``): unfreezing would thaw them too."""
    global _FREEZE_AT_EXIT
    if not _FREEZE_AT_EXIT:
        atexit.register(gc.freeze)
        _FREEZE_AT_EXIT = True
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


_FREEZE_AT_EXIT = False  #: whether :func:`_uncollected` registered its exit hook


def run(args: argparse.Namespace) -> int:
    if args.crossval:  # many fits: the collector stays on
        return _run(args)
    with _uncollected():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from rich.table import Table  # rich: loaded when a table is printed, not by --help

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


def _run_crossval(args: argparse.Namespace, console: Console) -> int:
    from rich.table import Table  # rich: loaded when a table is printed, not by --help

    from symfish.identify.crossval import crossval, selected
    from symfish.model.read import load_model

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
