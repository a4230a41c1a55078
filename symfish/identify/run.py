"""The identify job (one library function; the CLI, demo and notebook call it).

:func:`run_identify` reads the recordings, fits their gaits, builds (or loads
from the cache) the model's replay library, fits the coefficients, and writes
``<model>-calibrated.toml``, ``identify.json``, ``identify.nc`` (the fit as a
labelled Dataset) and ``identify.png`` into the output folder.
:func:`load_cases` (the recordings read and ready to replay) serves the predict
job too (:mod:`symfish.identify.prediction`).
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from symfish.identify.beat import beat_figures
from symfish.identify.calibrated import write_calibrated
from symfish.identify.cases import Replay, ReplayCase
from symfish.identify.fit import identify
from symfish.identify.labelled import write_fit_netcdf
from symfish.identify.page import page_beside, page_in_turn
from symfish.identify.replay import build_replay, replay_case
from symfish.identify.results import Fit
from symfish.identify.track import close_pools
from symfish.infra.atomic import atomic_write_text
from symfish.infra.background import a_core_is_free
from symfish.infra.errors import BadValue, IdentifyError
from symfish.markers.gait import measured_gait
from symfish.markers.layout import check_layout
from symfish.markers.read import MarkerScale, read_markers
from symfish.markers.summary import summarise
from symfish.model.fish import FishModel
from symfish.model.read import load_model
from symfish.water.records import coefficient_names
from symfish.water.skin_friction import with_friction_law

if TYPE_CHECKING:
    from symfish.identify.plots import FitPage

__all__ = [
    "IdentifyReport",
    "load_cases",
    "run_identify",
]

Progress = Callable[[str], None]


@dataclass(frozen=True)
class IdentifyReport:
    """What :func:`run_identify` did: the fit, the files it wrote, the recordings' figures."""

    model: FishModel
    fit: Fit
    calibrated: Path
    json: Path
    plot: Path
    netcdf: Path
    summaries: list[dict]
    build_seconds: float
    beats: list[dict] = field(default_factory=list)


def load_cases(
    model: FishModel,
    files: Sequence[str | Path],
    fps: float,
    scale: MarkerScale | None,
    head: tuple[int, int],
    repair: bool = False,
    order: int = 6,
    progress: Progress | None = None,
) -> tuple[Replay, list[ReplayCase], float]:
    """Read recordings, fit their gaits, build the replay: (replay, cases, build seconds)."""
    if not files:
        raise IdentifyError("no recordings given", [BadValue("--markers", [], "one or more CSV files")])
    recs = [read_markers(f, fps, scale, head, repair=repair) for f in files]
    if progress:
        progress(f"frame rate {fps:g} frames/s (from --fps; a recording cannot reveal a wrong one)")
    for r in recs:
        if model.markers is not None:
            check_layout(r, model.markers)
    gaits = [measured_gait(r, model, max_order=order) for r in recs]
    for r, g in zip(recs, gaits, strict=True):
        if progress:
            progress(
                f"{Path(r.file).name}: {g.f_hz:.3f} Hz, Fourier order {g.order}, body residual {g.residual_mm:.2f} mm"
            )
    t0 = time.perf_counter()
    if progress:
        progress(f"building the replay swimmer of {model.name} (compiled once, then cached)")
    replay = build_replay(model, fps, order=max(g.order for g in gaits))
    return replay, [replay_case(replay, r, g) for r, g in zip(recs, gaits, strict=True)], time.perf_counter() - t0


def _begin_page(model: FishModel, cases: Sequence[ReplayCase], title: str) -> FitPage:
    from symfish.identify.plots import begin_fit  # Matplotlib, imported here: in the page's own process

    return begin_fit(model, cases, title)


#: threads :func:`run_identify` replays the recordings on when a core is free (this one and the free one)
REPLAY_THREADS = 2

PROGRESS_EVERY = 10  #: the fit's progress line every this many evaluations (and the first)


def _every(n: int, progress: Progress) -> Callable[[int, float], None]:
    """A fit's progress callback that says evaluation ``i``'s cost when ``i`` is 1 or a multiple of ``n``."""

    def step(i: int, value: float) -> None:
        if i == 1 or i % n == 0:
            progress(f"  evaluation {i}: ½|r|² = {value / 2:.4g} m²")

    return step


def run_identify(
    model_source: str | Path,
    files: Sequence[str | Path],
    fps: float,
    scale: MarkerScale | None,
    head: tuple[int, int],
    out_dir: str | Path,
    fit: Sequence[str] | None = None,
    repair: bool = False,
    progress: Progress | None = None,
    friction_law: str | None = None,
) -> IdentifyReport:
    """Identify ``model_source``'s coefficients on ``files`` and write the results into ``out_dir``.

    ``friction_law`` (:data:`symfish.water.skin_friction.FRICTION_LAWS`) swims the model
    under that skin-friction law instead of its file's (the calibrated file records it).
    """
    model = load_model(model_source)
    if friction_law is not None:
        model = with_friction_law(model, friction_law)
    replay, cases, build_s = load_cases(model, files, fps, scale, head, repair, progress=progress)
    step = _every(PROGRESS_EVERY, progress) if progress else None
    # identify.png's first half (and Matplotlib's import) in a child process beside the fit, which then
    # finishes and saves it while this process writes the other files (identify.page), when a core is
    # idle; else here, first (on busy cores the two processes only share them, and the child's copies
    # of the parent's pages cost: 0.15-0.4 s more CPU at load 8, measured). With a core free the fit
    # also replays the recordings side by side (this core and that one; the same fit bit for bit; the
    # measurements: benchmarks/README.md, bench_cli)
    free = a_core_is_free()
    workers = REPLAY_THREADS if free else 1
    begin = partial(_begin_page, model, cases, f"{model.name}: identified coefficients")
    page = (page_beside if free else page_in_turn)(begin, replay)
    try:
        result = identify(replay, cases, fit, progress=step, workers=workers)
        out = Path(out_dir)
        shas = {c.recording.file: c.recording.sha256 for c in cases}
        summaries = [summarise(c.recording).as_dict() for c in cases]
        poses = result.poses  # each recording replayed as fitted: the coefficients, its start velocities
        beats = [beat_figures(replay, c, P) for c, P in zip(cases, poses, strict=True)]
        # the fitted band (symfish.model.band): measured tail-beat frequencies, fin amplitudes in the head frame
        freqs, amps = [s["tail_beat_hz"] for s in summaries], [b["fin_marker_amplitude_m"] for b in beats]
        band = {"tail_beat_hz": (min(freqs), max(freqs)), "tail_amplitude_m": (min(amps), max(amps))}
        calibrated = write_calibrated(model, result, shas, out, band)
        page.finish(poses, out / "identify.png", beats)  # saved beside the files below
    except BaseException:
        page.discard()  # a page never finished is closed, not left open, nor written
        raise
    finally:
        if workers > 1:  # the replays' threads joined: a later fork in this process finds none
            close_pools()
    try:
        doc = _fit_document(model, result, cases, summaries, beats, band, calibrated.name, build_s)
        js = atomic_write_text(out / "identify.json", json.dumps(doc, indent=2) + "\n")
        nc = write_fit_netcdf(model, result, shas, out / "identify.nc")
    except BaseException:
        with contextlib.suppress(Exception):  # the page's process is reaped; the write's error is raised
            page.result()
        raise
    plot = page.result()
    return IdentifyReport(model, result, calibrated, js, plot, nc, summaries, build_s, beats)


def _fit_document(
    model: FishModel,
    result: Fit,
    cases: Sequence[ReplayCase],
    summaries: Sequence[dict],
    beats: Sequence[dict],
    band: dict,
    calibrated_name: str,
    build_s: float,
) -> dict:
    """identify.json's content: the fit (values, errors, covariance, warnings, counts, seconds), the
    fitted band and each recording's figures (its summary and within-beat figures)."""
    return {
        "model": model.name,
        "model_sha256": model.sha256,
        "calibrated_model": calibrated_name,
        "friction_law": model.water.friction_law,
        "fitted": list(result.names),
        "values": result.values.tolist(),
        "std_errors": result.std_errors.tolist(),
        "correlation": result.correlation.tolist(),
        "covariance": None if result.covariance is None else result.covariance.tolist(),
        "covariance_inflation": result.inflation,
        "band": band,
        "coefficients": dict(zip(coefficient_names(model), result.coefficients.tolist(), strict=True)),
        "start": dict(zip(coefficient_names(model), result.start.tolist(), strict=True)),
        "condition_number": result.condition,
        "warnings": list(result.warnings),
        "residual_rms_m": result.residual_rms_m,
        "rollouts": result.rollouts,
        "jacobian_evaluations": result.jacobians,
        "fit_seconds": result.seconds,
        "build_seconds": build_s,
        "status": result.status,
        "recordings": [
            {
                "file": c.recording.file,
                "sha256": c.recording.sha256,
                "fourier_order": c.gait.order,
                "body_residual_mm": c.gait.residual_mm,
                **s,
                "within_beat": b,
            }
            for c, s, b in zip(cases, summaries, beats, strict=True)
        ],
    }
