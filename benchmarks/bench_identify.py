"""Benchmark: identify the srl_tendon_fish on two real recordings, predict the others; the EBT peer beside it.

Prints JSON lines (``bench`` names each):

* ``machine`` — cores and the 1-minute load average (the 2 cores are shared);
Everything below runs once per skin-friction law (``friction_law``: ``quadratic``, constant Cf;
``laminar``, Blasius Cf ∝ Re^−½ — :mod:`symfish.skin_friction`), each line naming it:

* ``replay_build`` — building the replay swimmer and compiling its frame step (cold cache, ``-O0``),
  then again from the cache;
* ``identify`` — the fit on ``markers_f1_00`` + ``markers_f1_75``: wall time (``cold_total_s`` adds
  the cold build), rollouts, Jacobian evaluations, fitted values, standard errors, final cost,
  warnings, status (converged or capped) (target ≤ 10 s cold, ≤ 3 s cached; the CMA-ES peer of the
  fishsim project used ≈ 2 000 rollouts);
* ``predict`` — one line per recording: measured and predicted speed, error (%), and the EBT peer's
  (two constants fitted on the same two recordings, :mod:`symfish.identify.ebt`);
* ``summary`` — mean |error| over the held-out recordings, for symfish and the peer.

Run: ``.venv/bin/python benchmarks/bench_identify.py`` (minutes on a loaded machine: the compile dominates).
"""

from __future__ import annotations

import json
import os
import tempfile
import time

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-")

import numpy as np  # noqa: E402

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
    ours, theirs = [], []
    for p in predict(replay, list(cases.values()), fit.coefficients):
        name = os.path.basename(p.file)
        ebt = peer.speed(ebt_inputs(recs[name]))
        ebt_err = 100 * (ebt - p.measured_speed_m_s) / p.measured_speed_m_s
        emit(bench="predict", friction_law=law, file=name, held_out=name not in TRAIN,
             **{k: v for k, v in p.as_dict().items() if k != "file"}, ebt_speed_m_s=ebt, ebt_error_pct=ebt_err)
        if name not in TRAIN:
            ours.append(abs(p.error_pct))
            theirs.append(abs(ebt_err))
    emit(bench="summary", friction_law=law, held_out_mean_abs_error_pct=float(np.mean(ours)),
         ebt_held_out_mean_abs_error_pct=float(np.mean(theirs)), floor_pct=10.0,
         ebt_alpha=peer.alpha, ebt_beta=peer.beta)


def main() -> None:
    emit(bench="machine", cores=os.cpu_count(), load_average_1min=os.getloadavg()[0])
    model = load_model("srl_tendon_fish")
    recs = {n: read_markers(data_path("fishsim/" + n), 60.0, parse_scale("0,1=0.142")) for n in FISHSIM_RECORDINGS}
    gaits = {n: measured_gait(r, model) for n, r in recs.items()}
    peer = fit_ebt([ebt_inputs(recs[n]) for n in TRAIN])
    for law in FRICTION_LAWS:
        run_law(law, recs, gaits, peer)
    emit(bench="machine_after", load_average_1min=os.getloadavg()[0])


if __name__ == "__main__":
    main()
