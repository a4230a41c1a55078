"""``symfish sweep``: the operating-region map (SPEC §7), speed over TBF × wavelength.

Every cell swims until steady (:mod:`symfish.swim.steady`) within ``--max-duration``;
the summary counts the steady, not steady, no-beat (f = 0) and failed cells and
those whose servos saturate. Exit status 0 when every cell swam, 1 when some
cells failed (each listed with its reason; the others are kept and written),
2 for bad options.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from symfish.cli.args import add_result_arguments, positive_float, positive_int, result_formats
from symfish.cli.console import make_console
from symfish.cli.progress import step
from symfish.cli.verbs import SUMMARIES
from symfish.cli.wave_args import add_swim_gait_arguments, duration_span
from symfish.infra.errors import BadValue, SimulationError
from symfish.swim.options import SweepSpec
from symfish.waves.options import DEFAULT_WAVE

__all__ = ["add_parser", "run", "grid", "span", "sweep_spec"]


def grid(text: str) -> tuple[int, int]:
    """``NFxNL``: grid points in frequency × wavelength, each >= 1."""
    try:
        nf, nl = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NFxNL, e.g. 50x50") from None
    if nf < 1 or nl < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: at least one point each way")
    return nf, nl


def span(text: str) -> tuple[float, float]:
    """``LO:HI``, two numbers with LO <= HI."""
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not LO:HI, e.g. 0:2.8") from None
    if not lo <= hi:
        raise argparse.ArgumentTypeError(f"{text!r}: LO must not exceed HI")
    return lo, hi


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    d = SweepSpec()
    p = sub.add_parser(
        "sweep",
        help=SUMMARIES["sweep"],
        description="Servo-driven swims from rest over a grid of tail-beat frequencies and "
        "wavelengths, batched (CasADi map) and run on local cores or a Dask cluster.",
    )
    p.add_argument(
        "--grid", type=grid, default=(50, 50), metavar="NFxNL", help="frequencies × wavelengths (default 50x50)"
    )
    p.add_argument(
        "--f-range", type=span, default=(0.0, 2.8), metavar="LO:HI", help="tail-beat frequencies (Hz, default 0:2.8)"
    )
    p.add_argument(
        "--wavelength-range",
        type=span,
        default=(0.8, 2.2),
        metavar="LO:HI",
        help="wavelengths (body lengths, default 0.8:2.2: the paper's 1.2:2.2 and the "
        f"default wave's {DEFAULT_WAVE.wavelength_L:g})",
    )
    p.add_argument(
        "--wave",
        default=d.family,
        metavar="FAMILY",
        help=f"wave family (default {d.family} with the default wave's c1 = 0.002, "
        "c2 = 0.00835, c3 = 0.346; another family takes its own defaults, see "
        "`symfish families`)",
    )
    add_swim_gait_arguments(p, frequency=False, amplitude_default=None)
    p.add_argument(
        "--duration",
        type=positive_float,
        default=d.duration_s,
        help=f"shortest swim (s, default {d.duration_s:g}); a cell not yet steady swims on, at most --max-duration",
    )
    p.add_argument(
        "--max-duration",
        type=positive_float,
        default=d.max_duration_s,
        metavar="S",
        help=f"longest swim (s, default {d.max_duration_s:g}); a cell not steady by then "
        "is marked not steady (hatched on the map, status in ore.nc)",
    )
    p.add_argument(
        "--dt",
        type=positive_float,
        default=d.dt_s,
        help=f"largest integration step (s, default {d.dt_s:g}; the step is chosen "
        "from the model, smaller when it is stiff)",
    )
    p.add_argument(
        "--measure",
        type=positive_float,
        default=d.measure_s,
        help="speed of a cell the steady rule cannot measure (too short for its two "
        f"windows) taken over the last MEASURE s (default {d.measure_s:g})",
    )
    p.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask distributed scheduler (default: local cores)"
    )
    p.add_argument("--workers", type=positive_int, help="local worker processes (default: all cores)")
    p.add_argument(
        "--widen-band",
        action="store_true",
        help="on a calibrated model, sweep the frequencies (and amplitude) asked even outside its "
        "fitted band (default: kept inside it)",
    )
    p.add_argument(
        "--out",
        default="sweep-output",
        metavar="DIR",
        help="folder for ore.csv (or ore.nc), ore_map.png, ore_lines.png (default sweep-output)",
    )
    add_result_arguments(p)
    return p


def _in_band(
    console,
    spec: SweepSpec,
    f_range: tuple[float, float],  # noqa: ANN001 - a rich Console
    widen: bool,
) -> tuple[tuple[float, float], SweepSpec]:
    """The frequency range (and amplitude) kept in a calibrated model's band (:mod:`symfish.model.band`), said."""
    from symfish.model.band import keep_in_band
    from symfish.model.read import load_model

    model = load_model(spec.model)
    L = model.body_length_m
    amp = None if spec.tail_amplitude_L is None else (spec.tail_amplitude_L * L,) * 2
    f_range, amp, note, warning = keep_in_band(model, f_range, amp, widen)
    if note:
        console.print(note, highlight=False)
    if warning:
        console.print(f"[yellow]warning:[/] {warning}", highlight=False)
    return f_range, spec if amp is None else replace(spec, tail_amplitude_L=amp[0] / L)


def sweep_spec(args: argparse.Namespace) -> SweepSpec:
    """The :class:`SweepSpec` of the options; SimulationError if the measuring window is bad."""

    from symfish.waves import get_family

    if not 0 < args.measure < args.duration:
        raise SimulationError(
            "the speed is measured over part of each swim",
            [BadValue("--measure", args.measure, f"> 0 and < --duration ({args.duration:g} s)")],
        )
    if args.max_duration < args.duration:
        raise SimulationError(
            "the longest swim must not be shorter than the shortest",
            [BadValue("--max-duration", args.max_duration, f"≥ --duration ({args.duration:g} s)")],
        )
    get_family(args.wave)  # an unknown family fails before any swim
    params = SweepSpec().params if args.wave == DEFAULT_WAVE.family else ()
    return replace(
        SweepSpec(),
        model=args.model,
        family=args.wave,
        params=params,
        tail_amplitude_L=args.amplitude,
        duration_s=args.duration,
        max_duration_s=args.max_duration,
        measure_s=args.measure,
        dt_s=args.dt,
    )


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from symfish.infra.executor import LocalExecutor
    from symfish.studies.ore import run_sweep
    from symfish.studies.ore_plots import PAPER_PEAK
    from symfish.studies.ore_result import edge_note, status_summary

    console = make_console()
    spec = sweep_spec(args)
    (nf, nl), (f0, f1), (l0, l1) = args.grid, args.f_range, args.wavelength_range
    (f0, f1), spec = _in_band(console, spec, (f0, f1), args.widen_band)
    executor = None if args.scheduler or args.workers is None else LocalExecutor(args.workers)
    with step(console, f"{nf * nl} swims of {duration_span(spec.duration_s, spec.max_duration_s)}", spinner=False):
        sweep = run_sweep(
            np.linspace(f0, f1, nf),
            np.linspace(l0, l1, nl),
            args.out,
            spec=spec,
            executor=executor,
            scheduler=args.scheduler,
            progress=True,
            formats=result_formats(args),
            command=args.command_line,
        )
    f, lam, u = sweep.peak()
    console.print(
        f"{sweep.meta['swims']} swims ({sweep.meta['method']}, "
        f"{_steps(sweep.meta)}) in {sweep.meta['wall_s']:.2f} s on "
        f"{sweep.meta['executor']}",
        highlight=False,
    )
    paper = (
        (
            f" (paper: {100 * PAPER_PEAK['speed_m_s']:.2f} cm/s at {PAPER_PEAK['f_hz']:g} Hz, "
            f"λ = {PAPER_PEAK['wavelength']:g})"
        )
        if args.model == "paper_fish"
        else ""
    )
    console.print(status_summary(sweep), highlight=False)
    console.print(
        f"peak (steady cells): {100 * u:.2f} cm/s at {f:.3g} Hz, λ = {lam:.3g} L{edge_note(sweep)}{paper}",
        highlight=False,
    )
    for line in sweep.failures:
        console.print(f"failed cell: {line}", highlight=False, markup=False)
    console.print("files: " + ", ".join(str(p) for p in sweep.files), highlight=False)
    return 1 if sweep.failures else 0


def _steps(meta: dict) -> str:
    """The cells' integration steps (ms): ``step 10 ms`` or, where the bands differ, ``steps 5.26–10 ms``."""
    import numpy as np

    grid = np.asarray(meta.get("dt_s_grid", meta["dt_s"]), dtype=float)
    lo, hi = 1e3 * float(grid.min()), 1e3 * float(grid.max())
    return f"step {lo:.3g} ms" if f"{lo:.3g}" == f"{hi:.3g}" else f"steps {lo:.3g}–{hi:.3g} ms"
