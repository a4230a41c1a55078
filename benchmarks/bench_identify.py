"""Benchmark: identify the srl_tendon_fish on two real recordings, predict the others; the EBT peer beside it.

Prints JSON lines (``bench`` names each):

* ``machine`` — cores and the 1-minute load average (the 2 cores are shared);
* ``replay_phases``, ``fit_phases`` — where the time goes (cProfile, quadratic law, a cold cache of
  its own): deriving the dynamics (the model's and those at Cm = 0 and 1), assembling the swim, the
  stage Jacobians, C generation, the C compiler, loading; in the fit the rollouts (compiled), the
  residual and its Jacobian (NumPy), the solver's own algebra and its callback, and the counts;
Everything below runs once per skin-friction law (``friction_law``: ``quadratic``, constant Cf;
``laminar``, Blasius Cf ∝ Re^−½ — :mod:`symfish.skin_friction`), each line naming it:

* ``replay_build`` — building the replay swimmer and compiling its frame step (cold cache, clang ``-O1``),
  then again from the cache;
* ``identify`` — the fit on ``markers_f1_00`` + ``markers_f1_75``: wall time (``cold_total_s`` adds
  the cold build), rollouts, Jacobian evaluations, fitted values, standard errors, final cost,
  warnings, status (converged or capped) (target ≤ 10 s cold, ≤ 3 s cached; the CMA-ES peer of the
  fishsim project used ≈ 2 000 rollouts);
* ``predict`` — one line per recording: measured and predicted speed, error (%), and the EBT peer's
  (two constants fitted on the same two recordings, :mod:`symfish.identify.ebt`);
* ``summary`` — mean |error| over the held-out recordings, for symfish and the peer, and how many held-out
  measured speeds fall inside their prediction's 95 % band (coefficient covariance inflated for correlated
  frames, :mod:`symfish.identify.uncertainty`) with the bands' mean half-width (% of the prediction);
* ``crossval`` (only with ``--crossval``) — the same fit on other sets of recordings: all four
  (how well one coefficient set can follow every recording at once), each leave-one-out triple
  and the two extremes (f0_50 + f2_25), at a 200-evaluation cap: errors of all four predictions,
  the held-out mean, the worst in-sample error, fitted values, status and warnings, each held-out
  prediction's 95 % band and whether it covers the measured speed;
* ``band_coverage`` (with ``--crossval``) — over the leave-one-out fits: the fraction of held-out
  measured speeds inside their band, and the bands' mean half-width (% of the prediction).

Run: ``.venv/bin/python benchmarks/bench_identify.py`` (≈ 30 s on the loaded 2-core machine: the C compiles dominate).
"""

from __future__ import annotations

import cProfile
import json
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-")

import numpy as np  # noqa: E402

from symfish.caches import clear_caches  # noqa: E402
from symfish.data import FISHSIM_RECORDINGS, data_path  # noqa: E402
from symfish.identify.ebt import ebt_inputs, fit_ebt  # noqa: E402
from symfish.identify.fit import identify, predict  # noqa: E402
from symfish.identify.replay import build_replay, replay_case  # noqa: E402
from symfish.markers import parse_scale, read_markers  # noqa: E402
from symfish.markers.gait import measured_gait  # noqa: E402
from symfish.model import load_model  # noqa: E402
from symfish.skin_friction import FRICTION_LAWS, with_friction_law  # noqa: E402

TRAIN = ("markers_f1_00.csv", "markers_f1_75.csv")


def emit(**kw: object) -> None:
    print(json.dumps(kw), flush=True)


def _cumulative(stats: pstats.Stats, *names: str) -> float:
    """Cumulative seconds of the profiled functions called ``names`` (file:function suffixes)."""
    return sum(v[3] for (f, _, fn), v in stats.stats.items() if any(f"{f}:{fn}".endswith(n) for n in names))


def phases(recs: dict, gaits: dict) -> None:
    """``replay_phases`` and ``fit_phases`` of the quadratic law, cold (a cache folder and in-process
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
    swim = _cumulative(st, "system.py:build_swim") - _cumulative(st, "coefficients.py:coefficient_loads")
    part = {"derive_s": _cumulative(st, "build.py:build_dynamics"), "swim_assembly_s": swim,
            "stage_jacobians_s": _cumulative(st, "replay.py:_rk4_frame"),
            "generate_c_s": _cumulative(st, "cache.py:generate_c"),
            "c_compiler_s": _cumulative(st, "subprocess.py:run"), "load_s": _cumulative(st, "cache.py:load_external")}
    emit(bench="replay_phases", friction_law="quadratic", total_s=total, **part,
         other_s=total - sum(part.values()), rhs_instructions=replay.system.functions["rhs"].n_instructions(),
         library_bytes=sum(p.stat().st_size for p in Path(os.environ["SYMFISH_CACHE"]).glob("replay_*.so")))
    cases = [replay_case(replay, recs[n], gaits[n]) for n in TRAIN]
    prof = cProfile.Profile()
    fit = prof.runcall(identify, replay, cases)
    st = pstats.Stats(prof)
    run, resid = _cumulative(st, "track.py:run_case"), _cumulative(st, "track.py:_residual")
    algebra = _cumulative(st, "dogbox.py:dogbox") - _cumulative(st, "fit.py:evaluate")
    emit(bench="fit_phases", friction_law="quadratic", total_s=fit.seconds, rollouts_s=run - resid,
         residual_and_jacobian_s=resid, solver_and_callback_s=algebra,
         per_rollout_ms=1e3 * (run - resid) / fit.rollouts, frames_per_rollout=[c.recording.n_frames for c in cases],
         rollouts=fit.rollouts, jacobians=fit.jacobians, evaluations=len(fit.history), status=fit.status)
    os.environ["SYMFISH_CACHE"] = cache
    clear_caches()


def run_law(law: str, recs: dict, gaits: dict, peer) -> None:
    """Build, fit on TRAIN and predict all four under one skin-friction law."""
    model = with_friction_law(load_model("srl_tendon_fish"), law)
    order = max(g.order for g in gaits.values())
    t0 = time.perf_counter()
    replay = build_replay(model, 60.0, order=order)
    cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    replay = build_replay(model, 60.0, order=order)
    emit(bench="replay_build", friction_law=law, cold_s=cold, cached_s=time.perf_counter() - t0,
         fourier_order=order)
    cases = {n: replay_case(replay, recs[n], gaits[n]) for n in FISHSIM_RECORDINGS}
    fit = identify(replay, [cases[n] for n in TRAIN])
    emit(bench="identify", friction_law=law, fit_s=fit.seconds, cold_total_s=cold + fit.seconds,
         rollouts=fit.rollouts, jacobians=fit.jacobians,
         fitted=dict(zip(fit.names, fit.values.tolist(), strict=True)),
         std_errors=dict(zip(fit.names, fit.std_errors.tolist(), strict=True)),
         residual_rms_mm={os.path.basename(k): 1000 * v for k, v in fit.residual_rms_m.items()},
         cost_m2=fit.history[-1] / 2, warnings=list(fit.warnings), status=fit.status,
         target_cold_s=10.0, target_cached_s=3.0)
    ours, theirs, covered, halves = [], [], [], []
    for p in predict(replay, list(cases.values()), fit.coefficients, fit.covariance, fit.names):
        name = os.path.basename(p.file)
        ebt = peer.speed(ebt_inputs(recs[name]))
        ebt_err = 100 * (ebt - p.measured_speed_m_s) / p.measured_speed_m_s
        emit(bench="predict", friction_law=law, file=name, held_out=name not in TRAIN,
             **{k: v for k, v in p.as_dict().items() if k != "file"}, ebt_speed_m_s=ebt, ebt_error_pct=ebt_err)
        if name not in TRAIN:
            ours.append(abs(p.error_pct))
            theirs.append(abs(ebt_err))
            covered.append(_covers(p))
            halves.append(_half_width_pct(p))
    emit(bench="summary", friction_law=law, held_out_mean_abs_error_pct=float(np.mean(ours)),
         ebt_held_out_mean_abs_error_pct=float(np.mean(theirs)), floor_pct=10.0,
         ebt_alpha=peer.alpha, ebt_beta=peer.beta, covariance_inflation=fit.inflation,
         held_out_band_coverage=float(np.mean(covered)), band_mean_half_width_pct=float(np.mean(halves)))


def _covers(p) -> bool:
    return bool(p.predicted_speed_low_m_s <= p.measured_speed_m_s <= p.predicted_speed_high_m_s)


def _half_width_pct(p) -> float:
    return 50.0 * (p.predicted_speed_high_m_s - p.predicted_speed_low_m_s) / p.predicted_speed_m_s


def crossval(law: str, recs: dict, gaits: dict) -> None:
    """``crossval`` lines (module docstring)."""
    model = with_friction_law(load_model("srl_tendon_fish"), law)
    replay = build_replay(model, 60.0, order=max(g.order for g in gaits.values()))
    names = list(FISHSIM_RECORDINGS)
    cases = {n: replay_case(replay, recs[n], gaits[n]) for n in names}
    sets = {"all_four": names, "extremes": [names[0], names[-1]]}
    sets.update({f"without_{n[8:-4]}": [m for m in names if m != n] for n in names})
    covered, halves = [], []
    for label, train in sets.items():
        fit = identify(replay, [cases[n] for n in train], max_evaluations=200)
        predictions = predict(replay, list(cases.values()), fit.coefficients, fit.covariance, fit.names)
        errors = {os.path.basename(p.file): p.error_pct for p in predictions}
        held = [abs(e) for n, e in errors.items() if n not in train]
        bands = {os.path.basename(p.file): {"measured": p.measured_speed_m_s, "low": p.predicted_speed_low_m_s,
                                            "predicted": p.predicted_speed_m_s, "high": p.predicted_speed_high_m_s,
                                            "covers": _covers(p)}
                 for p in predictions if os.path.basename(p.file) not in train}
        if label.startswith("without_"):
            covered += [b["covers"] for b in bands.values()]
            halves += [_half_width_pct(p) for p in predictions if os.path.basename(p.file) not in train]
        emit(bench="crossval", friction_law=law, fit_on=label, errors_pct=errors,
             held_out_mean_abs_error_pct=float(np.mean(held)) if held else None,
             in_sample_max_abs_error_pct=max(abs(errors[n]) for n in train),
             fitted=dict(zip(fit.names, fit.values.tolist(), strict=True)), evaluations=len(fit.history),
             status=fit.status, warnings=list(fit.warnings), fit_s=fit.seconds, covariance_inflation=fit.inflation,
             held_out_bands=bands)
    emit(bench="band_coverage", friction_law=law, fits="leave-one-out", held_out=len(covered),
         coverage=float(np.mean(covered)), mean_half_width_pct=float(np.mean(halves)), nominal=0.95)


def main() -> None:
    emit(bench="machine", cores=os.cpu_count(), load_average_1min=os.getloadavg()[0])
    model = load_model("srl_tendon_fish")
    recs = {n: read_markers(data_path("fishsim/" + n), 60.0, parse_scale("0,1=0.142")) for n in FISHSIM_RECORDINGS}
    gaits = {n: measured_gait(r, model) for n, r in recs.items()}
    peer = fit_ebt([ebt_inputs(recs[n]) for n in TRAIN])
    phases(recs, gaits)
    for law in FRICTION_LAWS:
        run_law(law, recs, gaits, peer)
    if "--crossval" in sys.argv:
        for law in FRICTION_LAWS:
            crossval(law, recs, gaits)
    emit(bench="machine_after", load_average_1min=os.getloadavg()[0])


if __name__ == "__main__":
    main()
