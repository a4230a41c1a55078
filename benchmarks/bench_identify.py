"""Benchmark: identify the srl_tendon_fish on two real recordings, predict the others; the EBT peer beside it.

Prints JSON lines (``bench`` names each):

* ``machine`` — cores and the 1-minute load average (the 2 cores are shared);
* ``fin_kinematics`` — per recording, the fin's angle (markers 7 → 8 against the replayed chain's last
  link) and Lighthill's normal speed at the tip from each (what the reactive thrust sees);
* ``replay_phases``, ``fit_phases`` — where the time goes (cProfile, the bundled model, a cold cache of
  its own): deriving the dynamics (the model's and those at Cm = 0 and 1), assembling the swim, the
  stage Jacobians, C generation, the C compiler, loading; in the fit the rollouts (compiled), the
  residual and its Jacobian (NumPy), the solver's own algebra and its callback, and the counts;
Everything below runs once per term set (``term_set``): the bundled model's own (the set leave-one-out
selected, :data:`symfish.identify.crossval.TERM_SETS`; ``bundled``) and, as the peer in the same run, the
quadratic law with no optional term (the calibration before issue 20), each line naming it:

* ``replay_build`` — building the replay swimmer and compiling its frame step (cold cache, clang ``-O1``),
  then again from the cache;
* ``identify`` — the fit on ``markers_f1_00`` + ``markers_f1_75``, twice: ``cold_total_s`` = the cold build
  plus the first fit, ``cached_total_s`` = the cached build plus the fit again (targets ≤ 10 s and ≤ 3 s);
  rollouts, Jacobian evaluations, fitted values with their ranges and which end on a bound, standard
  errors, final cost, warnings, status (converged or capped) (the CMA-ES peer of the fishsim project used
  ≈ 2 000 rollouts);
* ``predict`` — one line per recording: measured and predicted speed, its 95 % band, error (%), and the
  EBT peer's (two constants fitted on the same two recordings, :mod:`symfish.identify.ebt`);
* ``summary`` — mean |error| (% and mm/s) over the held-out recordings, for symfish and the peer, and how
  many held-out measured speeds fall inside their prediction's 95 % band (coefficient covariance inflated
  for correlated frames, :mod:`symfish.identify.uncertainty`) with the bands' mean half-width (%);
* ``nominal`` — per recording, the bundled model at its file's typical coefficients: measured and
  predicted speed, the head's within-beat yaw (deg) and surge (m/s) amplitudes, measured and simulated;
* ``bounds_lifted`` — the fit on the same two recordings with added mass, friction and the trailing-edge
  scale boxed only by ``LIFTED`` (far outside their physical ranges): where the data push them; then
  ``bounds_lifted_swim`` — the ``nominal`` figures at those values;
* ``loo`` (only with ``--crossval``) — the term-set table of ``symfish identify --crossval``: per term set
  and recording held out, measured and predicted speed, error, band and whether it covers, fitted values and
  those on a bound; ``loo_set`` per set: mean |error| (%, mm/s), fits on a bound, band coverage, seconds;
  ``loo_selected``: the set selected.

Run: ``.venv/bin/python benchmarks/bench_identify.py [--crossval]`` (≈ 1 min; with ``--crossval`` 4 leave-one-out fits
per term set, ≈ 15 min on the loaded 2-core machine).
"""

from __future__ import annotations

import cProfile
import json
import math
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-")

import numpy as np  # noqa: E402

from symfish.data import FISHSIM_RECORDINGS, data_path  # noqa: E402
from symfish.gait.chain import planar_chain  # noqa: E402
from symfish.identify import track  # noqa: E402
from symfish.identify.beat import beat_figures, harmonic  # noqa: E402
from symfish.identify.crossval import crossval, selected  # noqa: E402
from symfish.identify.ebt import ebt_inputs, fit_ebt  # noqa: E402
from symfish.identify.fit import identify, predict  # noqa: E402
from symfish.identify.replay import build_replay, replay_case  # noqa: E402
from symfish.identify.track import predicted_speed, run_case  # noqa: E402
from symfish.infra.caches import clear_caches  # noqa: E402
from symfish.markers import parse_scale, read_markers, summarise  # noqa: E402
from symfish.markers.gait import measured_gait  # noqa: E402
from symfish.markers.midline import body_frames, chain_polyline  # noqa: E402
from symfish.model import load_model  # noqa: E402
from symfish.water.records import default_coefficients, record, with_terms  # noqa: E402

TRAIN = ("markers_f1_00.csv", "markers_f1_75.csv")


def emit(**kw: object) -> None:
    print(json.dumps(kw), flush=True)


def _cumulative(stats: pstats.Stats, *names: str) -> float:
    """Cumulative seconds of the profiled functions called ``names`` (file:function suffixes)."""
    return sum(v[3] for (f, _, fn), v in stats.stats.items() if any(f"{f}:{fn}".endswith(n) for n in names))


def phases(recs: dict, gaits: dict) -> None:
    """``replay_phases`` and ``fit_phases`` of the bundled model, cold (a cache folder and in-process
    memos of their own, cleared again after), under cProfile."""
    cache = os.environ["SYMFISH_CACHE"]
    os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-phases-")
    clear_caches()
    model = load_model("srl_tendon_fish")
    order = max(g.order for g in gaits.values())
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    replay = prof.runcall(build_replay, model, 60.0, order=order)
    total = time.perf_counter() - t0
    st = pstats.Stats(prof)
    swim = _cumulative(st, "compose.py:compose_swim") - _cumulative(st, "coefficients.py:coefficient_loads")
    part = {
        "derive_s": _cumulative(st, "build.py:build_dynamics"),
        "swim_assembly_s": swim,
        "stage_jacobians_s": _cumulative(st, "replay.py:_rk4_frame"),
        "generate_c_s": _cumulative(st, "cache.py:generate_c"),
        "c_compiler_s": _cumulative(st, "subprocess.py:run"),
        "load_s": _cumulative(st, "cache.py:load_external"),
    }
    emit(
        bench="replay_phases",
        term_set="bundled",
        total_s=total,
        **part,
        other_s=total - sum(part.values()),
        rhs_instructions=replay.system.functions["rhs"].n_instructions(),
        library_bytes=sum(p.stat().st_size for p in Path(os.environ["SYMFISH_CACHE"]).glob("replay_*.so")),
    )
    cases = [replay_case(replay, recs[n], gaits[n]) for n in TRAIN]
    prof = cProfile.Profile()
    before, track.MAX_WORKERS = track.MAX_WORKERS, 1  # the recordings in turn: cProfile sees only this thread
    try:
        fit = prof.runcall(identify, replay, cases)
    finally:
        track.MAX_WORKERS = before
    st = pstats.Stats(prof)
    run, resid = _cumulative(st, "track.py:run_case"), _cumulative(st, "track.py:_residual")
    # both stages (dogbox, then trf) inside least_squares, less the evaluations they (and the callback) ask for
    algebra = _cumulative(st, "least_squares.py:least_squares") - _cumulative(st, "fit.py:evaluate")
    emit(
        bench="fit_phases",
        term_set="bundled",
        total_s=fit.seconds,
        rollouts_s=run - resid,
        residual_and_jacobian_s=resid,
        solver_and_callback_s=algebra,
        per_rollout_ms=1e3 * (run - resid) / fit.rollouts,
        frames_per_rollout=[c.recording.n_frames for c in cases],
        rollouts=fit.rollouts,
        jacobians=fit.jacobians,
        evaluations=len(fit.history),
        status=fit.status,
    )
    os.environ["SYMFISH_CACHE"] = cache
    clear_caches()


def _record_ranges(model, names) -> dict:
    return {n: list(record(model, n).range) for n in names}


def run_set(label: str, model, recs: dict, gaits: dict, peer) -> None:
    """Build (cold, cached), fit on TRAIN twice and predict all four with one term set."""
    order = max(g.order for g in gaits.values())
    t0 = time.perf_counter()
    replay = build_replay(model, 60.0, order=order)
    cold = time.perf_counter() - t0
    cases = {n: replay_case(replay, recs[n], gaits[n]) for n in FISHSIM_RECORDINGS}
    fit = identify(replay, [cases[n] for n in TRAIN])
    t0 = time.perf_counter()
    replay = build_replay(model, 60.0, order=order)
    cached = time.perf_counter() - t0
    cases = {n: replay_case(replay, recs[n], gaits[n]) for n in FISHSIM_RECORDINGS}
    again = identify(replay, [cases[n] for n in TRAIN])
    emit(bench="replay_build", term_set=label, cold_s=cold, cached_s=cached, fourier_order=order)
    bound = next((w for w in fit.warnings if w.startswith("at a physical bound")), "")
    emit(
        bench="identify",
        term_set=label,
        friction_law=model.water.friction_law,
        terms=list(model.water.terms),
        fit_s=fit.seconds,
        cold_total_s=cold + fit.seconds,
        cached_total_s=cached + again.seconds,
        rollouts=fit.rollouts,
        jacobians=fit.jacobians,
        fitted=dict(zip(fit.names, fit.values.tolist(), strict=True)),
        ranges=_record_ranges(model, fit.names),
        on_a_bound=[n.strip() for n in bound.split(":", 1)[1].split(",")] if bound else [],
        std_errors=dict(zip(fit.names, fit.std_errors.tolist(), strict=True)),
        residual_rms_mm={os.path.basename(k): 1000 * v for k, v in fit.residual_rms_m.items()},
        cost_m2=fit.history[-1] / 2,
        warnings=list(fit.warnings),
        status=fit.status,
        target_cold_s=10.0,
        target_cached_s=3.0,
    )
    ours, mm, theirs, covered, halves = [], [], [], [], []
    for p in predict(replay, list(cases.values()), fit.coefficients, fit.covariance, fit.names):
        name = os.path.basename(p.file)
        ebt = peer.speed(ebt_inputs(recs[name]))
        ebt_err = 100 * (ebt - p.measured_speed_m_s) / p.measured_speed_m_s
        emit(
            bench="predict",
            term_set=label,
            file=name,
            held_out=name not in TRAIN,
            **{k: v for k, v in p.as_dict().items() if k != "file"},
            covers=_covers(p),
            ebt_speed_m_s=ebt,
            ebt_error_pct=ebt_err,
        )
        if name not in TRAIN:
            ours.append(abs(p.error_pct))
            mm.append(1000 * abs(p.predicted_speed_m_s - p.measured_speed_m_s))
            theirs.append(abs(ebt_err))
            covered.append(_covers(p))
            halves.append(_half_width_pct(p))
    emit(
        bench="summary",
        term_set=label,
        held_out_mean_abs_error_pct=float(np.mean(ours)),
        held_out_mean_abs_error_mm_s=float(np.mean(mm)),
        ebt_held_out_mean_abs_error_pct=float(np.mean(theirs)),
        floor_pct=5.0,
        floor_mm_s=7.0,
        ebt_alpha=peer.alpha,
        ebt_beta=peer.beta,
        covariance_inflation=fit.inflation,
        held_out_band_coverage=float(np.mean(covered)),
        band_mean_half_width_pct=float(np.mean(halves)),
    )


def _covers(p) -> bool:
    return bool(p.predicted_speed_low_m_s <= p.measured_speed_m_s <= p.predicted_speed_high_m_s)


def _half_width_pct(p) -> float:
    return 50.0 * (p.predicted_speed_high_m_s - p.predicted_speed_low_m_s) / p.predicted_speed_m_s


def loo(model) -> None:
    """``loo``, ``loo_set`` and ``loo_selected`` lines (module docstring)."""
    files = [data_path("fishsim/" + n) for n in FISHSIM_RECORDINGS]
    results = crossval(model, files, 60.0, parse_scale("0,1=0.142"), (0, 1))
    for r in results:
        for h in r.held_out:
            emit(
                bench="loo",
                term_set=r.term_set.name,
                held_out=h.file,
                measured_m_s=h.measured_m_s,
                predicted_m_s=h.predicted_m_s,
                error_pct=h.error_pct,
                low_m_s=h.low_m_s,
                high_m_s=h.high_m_s,
                covers=h.covered,
                fitted=h.values,
                on_a_bound=list(h.at_bound),
                status=h.status,
                fit_s=h.seconds,
            )
        emit(
            bench="loo_set",
            term_set=r.term_set.name,
            friction_law=r.term_set.friction_law,
            terms=list(r.term_set.terms),
            mean_abs_error_pct=r.mean_abs_error_pct,
            mean_abs_error_mm_s=1000 * r.mean_abs_error_m_s,
            fits_on_a_bound=r.fits_on_a_bound,
            band_coverage=r.band_coverage,
            build_s=r.build_seconds,
            fit_s=float(sum(h.seconds for h in r.held_out)),
        )
    emit(bench="loo_selected", term_set=selected(results).term_set.name)


def fin_kinematics(model, recs: dict, gaits: dict) -> None:
    """``fin_kinematics`` per recording: the fin's angle in the head frame (markers 7 → 8, and the replayed
    chain's last link) at the tail-beat frequency, amplitude (deg) and phase difference, and Lighthill's
    normal speed at the tip ``|i ω h + U h_x|`` (m/s, U the measured speed) from each — what the reactive
    thrust ``½ m W²`` sees."""
    chain = planar_chain(model)
    for n, r in recs.items():
        g, U = gaits[n], summarise(r).speed_m_s
        bf = body_frames(r, chain)
        k7, k8 = bf.markers.index(7), bf.markers.index(8)
        P = chain_polyline(chain, g.angles(r.t))
        om, out = 2 * math.pi * g.f_hz, {}
        for label, dx, dy, tip in (
            ("measured", bf.x[:, k8] - bf.x[:, k7], bf.y[:, k8] - bf.y[:, k7], bf.y[:, k8]),
            ("simulated", *(P[:, -1] - P[:, -2]).T, P[:, -1, 1]),
        ):
            a, pa = harmonic(r.t, np.arctan2(dy, dx), g.f_hz)
            h, ph = harmonic(r.t, tip, g.f_hz)
            out[label] = (a, pa, abs(1j * om * h * np.exp(1j * ph) + U * a * np.exp(1j * pa)))
        (am, pm, wm), (a_s, ps, ws) = out["measured"], out["simulated"]
        emit(
            bench="fin_kinematics",
            file=n,
            fin_angle_measured_deg=math.degrees(am),
            fin_angle_simulated_deg=math.degrees(a_s),
            fin_angle_phase_deg=math.degrees((ps - pm + math.pi) % (2 * math.pi) - math.pi),
            tip_normal_speed_measured_m_s=wm,
            tip_normal_speed_simulated_m_s=ws,
        )


#: the bounds lifted in ``bounds_lifted`` (coefficient → box): far beyond every physical range
LIFTED = {"added_mass": (1e-3, 50.0), "friction": (1e-3, 50.0), "trailing_edge": (1e-3, 50.0)}


def where_the_data_push(model, recs: dict, gaits: dict) -> None:
    """``nominal``: per recording, the speed and the head's within-beat yaw and surge (measured, simulated) at
    the model file's typical coefficients; ``bounds_lifted``: the fit on TRAIN with the coefficients that end
    on a bound boxed only by :data:`LIFTED` (a diagnosis of where the data push, not a calibration), then the
    same figures per recording at its values (TRAIN's from their fitted start velocities, the others' from
    the measured start)."""
    replay = build_replay(model, 60.0, order=max(g.order for g in gaits.values()))
    cases = {n: replay_case(replay, recs[n], gaits[n]) for n in FISHSIM_RECORDINGS}
    fit = identify(replay, [cases[n] for n in TRAIN], bounds=LIFTED, max_evaluations=200)
    emit(
        bench="bounds_lifted",
        term_set="bundled",
        lifted={k: list(v) for k, v in LIFTED.items()},
        fitted=dict(zip(fit.names, fit.values.tolist(), strict=True)),
        ranges=_record_ranges(model, fit.names),
        status=fit.status,
        warnings=list(fit.warnings),
    )
    fitted_start = dict(zip(TRAIN, fit.start_velocities, strict=True))  # the training recordings as fitted
    for label, c in (("nominal", default_coefficients(model)), ("bounds_lifted_swim", fit.coefficients)):
        for n, case in cases.items():
            v0 = fitted_start.get(n) if label == "bounds_lifted_swim" else None  # else from the measured start
            poses = run_case(replay, case, c, with_jacobian=False, v0=v0).poses
            b = beat_figures(replay, case, poses)
            emit(
                bench=label,
                term_set="bundled",
                file=n,
                measured_speed_m_s=summarise(recs[n]).speed_m_s,
                predicted_speed_m_s=predicted_speed(replay, case, poses),
                **{k: v for k, v in b.items() if k.startswith(("yaw", "surge"))},
            )


def _load() -> dict:
    with open("/proc/loadavg", encoding="ascii") as f:
        one, five, fifteen = (float(x) for x in f.read().split()[:3])
    return {"load_1min": one, "load_5min": five, "load_15min": fifteen}


def main() -> None:
    emit(bench="machine", cores=os.cpu_count(), **_load())
    model = load_model("srl_tendon_fish")
    recs = {n: read_markers(data_path("fishsim/" + n), 60.0, parse_scale("0,1=0.142")) for n in FISHSIM_RECORDINGS}
    gaits = {n: measured_gait(r, model) for n, r in recs.items()}
    peer = fit_ebt([ebt_inputs(recs[n]) for n in TRAIN])
    fin_kinematics(model, recs, gaits)
    phases(recs, gaits)
    run_set("bundled", model, recs, gaits, peer)
    run_set("quadratic", with_terms(model, (), "quadratic"), recs, gaits, peer)
    where_the_data_push(model, recs, gaits)
    if "--crossval" in sys.argv:
        loo(model)
    emit(bench="machine_after", **_load())


if __name__ == "__main__":
    main()
