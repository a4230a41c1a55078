"""``symfish demo [--model MODEL]``: the main job on one fish (default the paper fish).

Stages, one function each (``stage_*(demo: Demo) -> list[Path]``, listed in
:data:`STAGES`; each prints a rule header and the files it wrote), every one
on the demo's model:

1. dynamics: derive + compile, C code, pose plot;
2. gait: a wave the fish's servos can play (:func:`symfish.gait.playable.playable_wave`:
   the ``--wave``/``--param`` options of ``symfish gait`` as given, else the
   default wave, the paper's Lighthill cubic, its amplitude scaled down until
   the servo check passes) → checked gait → setpoint tables (CSV, JSON, C
   header), by :func:`symfish.export.gait_table`, + gait plots;
3. point to point: the closed-loop study of every wave family (CSV + plot);
4. operating region: a coarse ORE map (CSV + heat map + line plots);
5. optimisation: ``ocp/paper_p2p.toml`` with its model replaced by the demo's
   (the scenario actually solved is written to ``optimize/scenario.toml``;
   ``--quick``: one start, :data:`QUICK_OPTIMIZE`), and the optimum's setpoint tables;
6. calibration against the real fish's recordings;
7. a 3-D manoeuvre: the closed-loop swim to a target 0.2 m deeper and 90° to
   the side (:data:`MANOEUVRE_3D`), heading and depth controlled, with its 3-D
   plots in ``p2p3d/``. It swims the demo's model when that is a 6-DOF fish;
   a planar demo model cannot leave its plane, so the stage then swims the
   bundled ``paper_fish_3d`` and says so in its header.

A stage that raises a :class:`~symfish.infra.errors.SymfishError` is reported and
the demo goes on with the next; the exit status is then 1.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from rich.console import Console

from symfish.cli.args import add_model_argument
from symfish.cli.console import make_console
from symfish.cli.export import print_table_notes
from symfish.cli.gait import add_wave_arguments, print_check, wave_params
from symfish.cli.optimize import print_report
from symfish.cli.progress import step
from symfish.cli.sweep import edge_note
from symfish.infra.errors import SymfishError
from symfish.resources import scenario_path
from symfish.swim.options import p2p_families

__all__ = [
    "add_parser",
    "run",
    "Demo",
    "Stage",
    "STAGES",
    "stage_derive",
    "stage_gait",
    "stage_p2p",
    "stage_ore",
    "stage_optimize",
    "stage_calibrate",
    "stage_manoeuvre_3d",
    "SCENARIO",
    "MANOEUVRE_3D",
    "QUICK_OPTIMIZE",
]

#: The bundled optimisation scenario of stage 5 (its model is replaced by the demo's).
SCENARIO = "paper_p2p.toml"  # in symfish.resources (ocp/)
#: Stage 5 in quick mode: one start on half the RK4 steps (4 per period), with 10 % head-room for
#: what happens between them. A 6-DOF fish's NLP is interpreted: one start of paper_fish_3d took
#: 44 s of CPU at 8 steps per period and 5 % (103 iterations); 10 s at 4 and 5 %, whose 1 ms check
#: failed at 1.015 and took two tightened re-solves (26 s more); 8 s at 4 and 10 % (35 iterations),
#: passing its check at 0.981.
QUICK_OPTIMIZE = {"steps_per_period": 4, "margin": 0.1}
#: Stage 7: start and target of the centre of mass (m, z up): 0.2 m deeper, 90° to the left.
MANOEUVRE_3D = ((0.0, 0.0, 0.0), (0.0, 1.5, -0.2))


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run the whole pipeline on one fish (default the paper fish)")
    p.add_argument("--out", default="demo-output", help="folder for results and plots")
    add_model_argument(p)
    p.add_argument(
        "--quick", action="store_true", help="tiny settings (a few seconds per stage): checks a model goes through"
    )
    add_wave_arguments(p)
    return p


@dataclass(frozen=True)
class Demo:
    """What every stage gets: the console, the output folder, the model, quick (test) mode, and
    the wave options of stage 2 (family, SI parameters, wavelength in body lengths, frequency Hz,
    wave number rad/m: :func:`symfish.waves.wave_for`'s)."""

    console: Console
    out: Path
    model: str
    quick: bool = False
    wave_family: str | None = None
    wave_params: dict[str, float] = field(default_factory=dict)
    wavelength_L: float | None = None
    f_hz: float | None = None
    k_rad_m: float | None = None


Stage = Callable[[Demo], list[Path]]


def stage_derive(console: Console, model_name: str, out: Path, quick: bool = False) -> None:
    """Derive + compile (``quick``: derive only), print a summary, write the C code and a pose plot."""
    import numpy as np

    from symfish.compile.build import build_dynamics, jit_dynamics, write_codegen
    from symfish.infra.plots import plot_poses
    from symfish.model import load_model

    model = load_model(model_name)
    t0 = time.perf_counter()
    dyn = build_dynamics(model)
    elapsed = time.perf_counter() - t0
    console.rule(f"1. dynamics of {model.name}")
    console.print(
        f"coordinates q = ({', '.join(dyn.names)}); D {dyn.n_q}×{dyn.n_q}, "
        f"h and c {dyn.n_q}; derive + compile {1e3 * elapsed:.0f} ms"
    )
    counts = dyn.instructions()
    console.print("instructions: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    paths = write_codegen(dyn, out / "codegen")
    if quick:  # clang on a 6-DOF fish's dynamics took 14 s of CPU; no later quick stage loads it
        built = "not compiled in quick mode; the full demo compiles and caches it"
    else:
        built = "loaded from cache" if jit_dynamics(model)[1] else "compiled and cached"
    console.print(f"C code: {', '.join(str(p) for p in paths)} (shared library {built})")
    nose = model.links[0].length_m
    poses = [np.zeros(dyn.n_q)]
    for angles in ([0.3, -0.4], [-0.5, 0.6], [0.6, 0.6]):
        q = np.zeros(dyn.n_q)
        q[dyn.n_base :] = (angles * dyn.n_joints)[: dyn.n_joints]
        poses.append(q)
    plot = plot_poses(dyn, nose, poses, out / "poses.png")
    console.print(f"plot: {plot}")


def _stage_derive(demo: Demo) -> list[Path]:
    stage_derive(demo.console, demo.model, demo.out, demo.quick)  # prints its own header and files
    return []


def _files(console: Console, paths: list[Path]) -> list[Path]:
    console.print("files: " + ", ".join(str(p) for p in paths), highlight=False, soft_wrap=True)
    return paths


def stage_gait(demo: Demo) -> list[Path]:
    """A wave its servos can play → checked gait → CSV, JSON, C header tables + gait plots."""
    from symfish.export import gait_table, write_tables
    from symfish.export.gait_tables import playable_formats
    from symfish.gait import GaitOptions
    from symfish.gait.playable import playable_wave
    from symfish.gait.plots import plot_gait
    from symfish.model import load_model
    from symfish.waves import wave_label

    c = demo.console
    c.rule("2. gait: a wave its servos can play")
    model = load_model(demo.model)
    options = GaitOptions(rate_hz=200.0 if demo.quick else 1000.0)
    with step(c, "choosing the wave (servo check)"):
        chosen = playable_wave(
            model,
            options,
            family=demo.wave_family,
            params=demo.wave_params,
            wavelength_L=demo.wavelength_L,
            f_hz=demo.f_hz,
            k_rad_m=demo.k_rad_m,
        )
    wave = chosen.wave
    c.print(f"{wave_label(wave)}: {chosen.note()}", highlight=False, soft_wrap=True)
    if wave.wave_number:
        lam = 2 * math.pi / wave.wave_number
        c.print(f"λ = {lam / model.body_length_m:.3g} L = {lam:.4f} m (k = 2π/λ)", highlight=False)
    with step(c, "gait, servo check and table"):
        gt = gait_table(model, wave, options=options)
    print_check(c, gt.checked)
    print_table_notes(c, gt)
    formats, header_notes = playable_formats(gt.table)
    for note in header_notes:
        c.print(f"[yellow]note:[/] {note}", highlight=False, soft_wrap=True)
    paths = write_tables(gt.table, demo.out, f"{model.name}-{wave.family}", formats)
    cg = gt.checked
    paths += plot_gait(model, wave, cg.gait, cg.torques, demo.out / "gait", cg.check.envelope)
    return _files(c, paths)


def stage_p2p(demo: Demo) -> list[Path]:
    """The closed-loop point-to-point table of every wave family (CSV + trajectory plot)."""
    from symfish.swim import format_table, run_p2p

    c = demo.console
    c.rule("3. swimming: closed-loop point-to-point study")
    families = ("lh-cubic",) if demo.quick else p2p_families()
    with step(c, f"{len(families)} point-to-point swims", spinner=False):
        study = run_p2p(
            families, demo.out / "p2p", model=demo.model, max_time_s=2.0 if demo.quick else 20.0, progress=True
        )
    c.print(format_table(study), markup=False, highlight=False)
    return _files(c, [demo.out / "p2p" / "p2p.csv", demo.out / "p2p" / "p2p.png"])


def stage_ore(demo: Demo) -> list[Path]:
    """A coarse operating-region map: speed over TBF × wavelength (CSV + heat map + lines)."""
    import numpy as np

    from symfish.swim import SweepSpec, run_sweep
    from symfish.swim.ore import DEFAULT_WAVELENGTH_L
    from symfish.swim.ore_result import status_summary

    c = demo.console
    c.rule("4. swimming: operating region")
    nf, nl, swim_s = (4, 3, 2.0) if demo.quick else (25, 25, 5.0)
    c.print(
        f"coarse demo grid: {nf} TBFs × {nl} wavelengths, {swim_s:g} s swims "
        "(`symfish sweep` defaults to 50 × 50 with 10–30 s swims)",
        highlight=False,
    )
    spec = SweepSpec(
        model=demo.model, duration_s=swim_s, max_duration_s=4 * swim_s, measure_s=swim_s / 2
    )  # each swim on until steady, at most 4 × swim_s
    lam0, lam1 = DEFAULT_WAVELENGTH_L[[0, -1]]
    with step(c, f"{nf * nl} swims", spinner=False):
        sweep = run_sweep(
            np.linspace(0.0, 2.8, nf), np.linspace(lam0, lam1, nl), demo.out / "ore", spec=spec, progress=True
        )
    f, lam, u = sweep.peak()
    c.print(status_summary(sweep), highlight=False)
    c.print(
        f"peak (steady cells) {100 * u:.2f} cm/s at {f:.3g} Hz, λ = {lam:.3g} L{edge_note(sweep)} "
        f"({sweep.meta['swims']} swims in {sweep.meta['wall_s']:.2f} s)",
        highlight=False,
    )
    return _files(c, [demo.out / "ore" / n for n in ("ore.csv", "ore_map.png", "ore_lines.png")])


def stage_optimize(demo: Demo) -> list[Path]:
    """Optimise the paper's point-to-point scenario for the demo's model and export the tables."""
    from symfish.model import load_model
    from symfish.optimize.run import run_optimize
    from symfish.optimize.scenario import scenario_with_model

    c = demo.console
    folder = demo.out / "optimize"
    folder.mkdir(parents=True, exist_ok=True)
    scenario = scenario_with_model(
        scenario_path(SCENARIO), demo.model, folder / "scenario.toml", QUICK_OPTIMIZE if demo.quick else None
    )
    c.rule(f"5. waveform optimisation ({SCENARIO} for {load_model(demo.model).name})")
    with step(c, "optimising (the compiled solver is built on first use)"):
        report = run_optimize(scenario, folder, starts=1 if demo.quick else 4, export=True)
    print_report(c, report)
    return report.files


def stage_calibrate(demo: Demo) -> list[Path]:
    """The real fish: recordings' figures and gaits; (full demo) identify on two, predict all four."""
    from symfish.data import FISHSIM_RECORDINGS, data_path
    from symfish.identify.run import run_identify, run_predict, write_predictions
    from symfish.markers import parse_scale, read_markers, summarise
    from symfish.markers.gait import measured_gait
    from symfish.model import load_model

    c = demo.console
    c.rule("6. calibration against a real fish (symfish/data/fishsim, srl_tendon_fish)")
    model, scale = load_model("srl_tendon_fish"), parse_scale("0,1=0.142")
    files = [data_path("fishsim/" + n) for n in FISHSIM_RECORDINGS]
    for f in files:
        rec = read_markers(f, 60.0, scale)
        s, g = summarise(rec), measured_gait(rec, model)
        c.print(
            f"{f.name}: {s.tail_beat_hz:.3f} Hz, {s.speed_m_s:.4f} m/s, stride {s.stride_m:.3f} m, "
            f"St {s.strouhal:.2f}; gait order {g.order}, body residual {g.residual_mm:.2f} mm",
            highlight=False,
        )
    if demo.quick:
        c.print("quick mode: identify/predict skipped (their first run compiles the replay swimmer)")
        return []
    out = demo.out / "calibrate"
    # the bundled model's water is the term set leave-one-out selects (symfish identify --crossval)
    rep = run_identify(model.path, files[1:3], 60.0, scale, (0, 1), out, progress=c.print)
    c.print(
        ", ".join(
            f"{n} = {v:.4g} ± {e:.2g}"
            for n, v, e in zip(rep.fit.names, rep.fit.values, rep.fit.std_errors, strict=True)
        )
    )
    preds = run_predict(rep.calibrated, files, 60.0, scale, (0, 1), out / "speeds.png")
    for p in preds:
        band = (
            ""
            if p.predicted_speed_low_m_s is None
            else f", 95 % band {p.predicted_speed_low_m_s:.4f}–{p.predicted_speed_high_m_s:.4f}"
        )
        c.print(
            f"{Path(p.file).name}: measured {p.measured_speed_m_s:.4f} m/s, predicted "
            f"{p.predicted_speed_m_s:.4f} m/s ({p.error_pct:+.1f} %{band})",
            highlight=False,
        )
    return _files(
        c, [rep.calibrated, rep.json, rep.plot, write_predictions(preds, out / "predict.json"), out / "speeds.png"]
    )


def stage_manoeuvre_3d(demo: Demo) -> list[Path]:
    """A 3-D manoeuvre: heading and depth control to a target deeper and to the side (CSV + 3-D plots)."""
    import numpy as np

    from symfish.model import load_model
    from symfish.swim import format_table, run_p2p

    c = demo.console
    model = load_model(demo.model)
    spatial = model.base != "planar"
    name = model.name if spatial else "paper_fish_3d"
    c.rule(f"7. 3-D manoeuvre: {name}, 0.2 m deeper and 90° to the side")
    if not spatial:
        c.print(f"{model.name} is planar: the bundled 6-DOF fish {name} swims this stage", highlight=False)
    start, target = MANOEUVRE_3D
    with step(c, "3-D point-to-point swims (interpreted: no C build)", spinner=False):
        study = run_p2p(
            ("lh-cubic",),
            demo.out / "p2p3d",
            model=demo.model if spatial else name,
            start=start,
            target=target,
            max_time_s=2.0 if demo.quick else 20.0,
            progress=True,
        )
    c.print(format_table(study), markup=False, highlight=False)
    r = study.swims["lh-cubic"]
    c.print(
        f"lh-cubic: {'arrived' if study.arrived['lh-cubic'] else 'not arrived'} after {r.t[-1]:.2f} s, "
        f"depth {-r.com[-1, 2]:.3f} m, heading {np.degrees(r.q[-1, 3]):.0f}°, 3-D path "
        f"{study.row('lh-cubic').path_length_m:.3f} m (straight {study.straight_m:.3f} m)",
        highlight=False,
    )
    return _files(c, [demo.out / "p2p3d" / "p2p.csv", demo.out / "p2p3d" / "p2p.png"])


#: The demo's stages in order; append to extend the demo.
STAGES: list[Stage] = [
    _stage_derive,
    stage_gait,
    stage_p2p,
    stage_ore,
    stage_optimize,
    stage_calibrate,
    stage_manoeuvre_3d,
]


def run(args: argparse.Namespace) -> int:
    console = make_console()
    params = wave_params(args)  # a bad --param is refused before anything is written
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    demo = Demo(
        console,
        out,
        args.model,
        quick=args.quick,
        wave_family=args.wave,
        wave_params=params,
        wavelength_L=args.wavelength,
        f_hz=args.f,
        k_rad_m=args.k,
    )
    t0 = time.perf_counter()
    failed = []
    for stage in list(STAGES):
        try:
            stage(demo)
        except SymfishError as exc:
            failed.append(stage.__name__)
            console.print(f"[bold red]{stage.__name__} failed:[/] {exc}", highlight=False)
    wall = time.perf_counter() - t0
    if failed:
        console.print(
            f"[bold red]demo finished with {len(failed)} failed stage(s)[/] "
            f"({', '.join(failed)}) in {wall:.1f} s: results in {out.resolve()}"
        )
        return 1
    console.print(f"[bold green]demo finished[/] in {wall:.1f} s: results in {out.resolve()}")
    return 0
