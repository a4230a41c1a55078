"""Benchmark: gait + torques + servo check of the paper fish, and the per-sample QP IK.

Prints one JSON line per measurement (``bench`` names it); times are the
minimum over repeats (the 2 cores are shared with other work).

* ``pipeline`` — one tail-beat period at 1 kHz (909 samples at 1.1 Hz):
  :func:`~symfish.gait.solve_gait` (``closed-form``: CasADi "joint_motion"
  mapped over all samples; ``qp``: the per-sample QP with angle and speed
  limits) + :func:`~symfish.gait.gait_torques` (inverse dynamics + hydro load,
  U = 0.15 m/s) + :func:`~symfish.gait.check_servos`. Target ≤ 50 ms. Stage
  times are listed too; the first call (building the CasADi functions) is
  reported separately as ``cold_ms``.
* ``qp_ik`` — µs per sample of the warm-started IK over the same samples,
  two waves: ``moderate`` (no limit active) and ``paper-large`` (the paper's
  c1 = 0.2 set: angle and speed limits active). Variants on the same
  residuals and Jacobians (the compiled "ik_step" Function): persistent OSQP
  every Gauss–Newton step (``osqp``), the same with the unconstrained fast
  path (``osqp+fast``), ``qpsolvers.solve_qp(solver="osqp")`` per step, and
  the peers ``scipy.optimize.least_squares`` (bounded TRF) and SLSQP solving
  the whole bounded nonlinear fit per sample from the previous solution.
  ``max_dq_vs_osqp`` is the largest angle difference from the OSQP result
  (rad). Target ≤ 50 µs per sample.
* the same two on ``paper_fish_3d`` (yaw/pitch universal joints: the 3-D
  chain of :mod:`symfish.gait.spatial`, 4 joints, 3-D residuals) with the
  ``helical`` wave: ``helical`` (no limit active) and ``helical-large``
  (c3 = 1.1: the pitch joints' ±0.5 rad and the speed limits active), with
  the same peers on the same residuals — the 3-D IK cost against the planar.
* ``joint_motion`` — the swimmer's "joint_motion" Functions
  (:func:`symfish.swim.motion.wave_joint_motion`, chord and chain fits):
  CasADi instruction count and µs per sample of one mapped call over a
  period at 1 kHz, planar paper fish + lh-cubic against paper_fish_3d +
  lh-cubic and + helical.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable

import numpy as np
from scipy.optimize import least_squares, minimize

from symfish.gait import (
    IKOptions,
    build_qp_ik,
    check_servos,
    fit_closed_form,
    gait_torques,
    sample_times,
    solve_gait,
)
from symfish.gait.ik import QPIK
from symfish.gait.motion import evaluate_motion
from symfish.model import load_model
from symfish.swim.motion import wave_joint_motion
from symfish.waves import Wave, make_wave, wave_for

__all__ = ["main"]

REPEATS = 7
F_HZ = 1.1


def _emit(bench: str, **fields: object) -> None:
    load = round(os.getloadavg()[0], 2)  # the 2 cores are shared: read times with the load
    print(json.dumps({"bench": bench, "load1": load, **fields}, sort_keys=True), flush=True)


def _best(fn: Callable[[], object], repeats: int = REPEATS) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _waves(L: float) -> dict[str, Wave]:
    k = 2 * math.pi / 0.45
    return {
        "moderate": make_wave("lh-cubic", L=L, c1=0.05, c2=0.01736, c3=0.346, k=k, f=F_HZ),
        "paper-large": make_wave("lh-cubic", L=L, c1=0.2, c2=0.01736, c3=0.346, k=k, f=F_HZ),
    }


def _pipeline(model, wave: Wave, method: str) -> None:
    stages: dict[str, float] = {}

    def run() -> None:
        t0 = time.perf_counter()
        gait = solve_gait(model, wave, rate_hz=1000.0, method=method)
        t1 = time.perf_counter()
        torques = gait_torques(model, gait, forward_speed_m_s=0.15)
        t2 = time.perf_counter()
        check = check_servos(model, gait, torques)
        t3 = time.perf_counter()
        for key, value in (("gait_ms", t1 - t0), ("torques_ms", t2 - t1), ("check_ms", t3 - t2)):
            stages[key] = min(stages.get(key, math.inf), 1e3 * value)
        stages["samples"] = gait.n_samples
        stages["passed"] = check.passed

    cold = _best(run, 1)
    total = _best(run)
    _emit(
        "pipeline",
        model=model.name,
        method=method,
        wave=wave.family,
        cold_ms=round(1e3 * cold, 2),
        total_ms=round(1e3 * total, 2),
        target_ms=50.0,
        **{k: (round(v, 2) if isinstance(v, float) else v) for k, v in stages.items()},
    )


def _peer_solve(ik: QPIK, t: np.ndarray, peer: str) -> np.ndarray:
    q = np.zeros((t.size, ik.chain.n_joints))
    prev = None
    dt = float(t[1] - t[0])
    guess = fit_closed_form(ik.chain, ik.wave, t[:1])[0]
    for k, tk in enumerate(t):
        lo, hi = ik.bounds(prev, dt)
        x0 = np.clip(guess if prev is None else prev, lo, hi)
        tk = float(tk)
        if peer == "scipy.least_squares":
            res = least_squares(
                lambda x, tk=tk: ik.linearise(x, tk)[0],
                x0,
                jac=lambda x, tk=tk: ik.linearise(x, tk)[1],
                bounds=(lo, hi),
                method="trf",
                xtol=1e-12,
                ftol=1e-12,
                gtol=1e-12,
            )
        else:

            def fun(x: np.ndarray, tk: float = tk) -> tuple[float, np.ndarray]:
                r, J = ik.linearise(x, tk)
                return 0.5 * float(r @ r), J.T @ r

            res = minimize(
                fun,
                x0,
                jac=True,
                method="SLSQP",
                bounds=list(zip(lo, hi, strict=True)),
                options={"ftol": 1e-16, "maxiter": 100},
            )
        q[k] = prev = res.x
    return q


def _timed_solve(ik: QPIK, tt: np.ndarray, repeats: int) -> tuple[float, np.ndarray]:
    out: dict[str, np.ndarray] = {}

    def run() -> None:
        out["q"] = ik.solve(tt)[0]

    return _best(run, repeats), out["q"]


def _qp_ik(model, name: str, wave: Wave) -> None:
    t = sample_times(1 / F_HZ, 1000.0)
    ref = None
    for variant in ("osqp", "osqp+fast", "qpsolvers"):
        opts = IKOptions(fast_path=variant == "osqp+fast", backend="qpsolvers" if variant == "qpsolvers" else "osqp")
        ik = build_qp_ik(model, wave, opts)
        repeats = 3 if variant == "qpsolvers" else REPEATS
        tt = t if variant != "qpsolvers" else t[:100]
        ik.solve(tt[:5])
        ik.solver_calls = 0
        best, q = _timed_solve(ik, tt, repeats)
        ref = q if ref is None else ref
        _emit(
            "qp_ik",
            model=model.name,
            wave=name,
            variant=variant,
            us_per_sample=round(1e6 * best / tt.size, 2),
            samples=tt.size,
            target_us=50.0,
            solver_calls_per_sample=round(ik.solver_calls / tt.size / repeats, 3),
            max_dq_vs_osqp=float(np.abs(q - ref[: tt.size]).max()),
        )
    ik = build_qp_ik(model, wave)
    tt = t[:200]
    for peer in ("scipy.least_squares", "scipy.SLSQP"):
        out: dict[str, np.ndarray] = {}

        def run(peer: str = peer, out: dict = out) -> None:
            out["q"] = _peer_solve(ik, tt, peer)

        best = _best(run, 3)
        _emit(
            "qp_ik",
            model=model.name,
            wave=name,
            variant=peer,
            us_per_sample=round(1e6 * best / tt.size, 2),
            samples=tt.size,
            target_us=50.0,
            max_dq_vs_osqp=float(np.abs(out["q"] - ref[: tt.size]).max()),
        )


def _joint_motion(model, family: str) -> None:
    wave = wave_for(model.body_length_m, family)
    t = sample_times(1 / F_HZ, 1000.0)
    for method in ("chord", "chain"):
        motion = wave_joint_motion(model, family, method=method)
        evaluate_motion(motion, t, wave.p)
        best = _best(lambda motion=motion: evaluate_motion(motion, t, wave.p))
        _emit(
            "joint_motion",
            model=model.name,
            wave=family,
            method=method,
            instructions=motion.n_instructions(),
            us_per_sample=round(1e6 * best / t.size, 3),
        )


def main() -> None:
    """Run every measurement and print JSON lines."""
    model = load_model("paper_fish")
    waves = _waves(model.body_length_m)
    for method in ("closed-form", "qp"):
        _pipeline(model, waves["moderate"], method)
    _pipeline(model, waves["paper-large"], "qp")
    for name, wave in waves.items():
        _qp_ik(model, name, wave)
    fish3d = load_model("paper_fish_3d")
    waves3d = {
        "helical": wave_for(fish3d.body_length_m, "helical"),
        "helical-large": wave_for(fish3d.body_length_m, "helical", {"c3": 1.1}),
    }
    for method in ("closed-form", "qp"):
        _pipeline(fish3d, waves3d["helical"], method)
    _pipeline(fish3d, waves3d["helical-large"], "qp")
    for name, wave in waves3d.items():
        _qp_ik(fish3d, name, wave)
    for fish, family in ((model, "lh-cubic"), (fish3d, "lh-cubic"), (fish3d, "helical")):
        _joint_motion(fish, family)


if __name__ == "__main__":
    main()
