"""The swims of one chunk of an operating-region grid, each judged by the steady rule.

Every cell swims ``spec.duration_s`` from rest, in calls of
:func:`round_s` (half of it); a chunk whose cells are not all steady
(:mod:`symfish.swim.steady`) swims on from where it stopped, a further
:func:`round_s` at a time, up to ``spec.max_duration_s`` — the same compiled
batched call, so only the chunks that need it pay for it (the
grid is chunked by frequency, :func:`symfish.studies.ore.run_sweep`, and
settling depends mostly on the beat). Each cell is measured when it is first
steady, over the rule's last window of whole beats, or at the bound (not
steady). The cells of a chunk are judged together, on one array of their samples
(:func:`symfish.swim.steady.steady_states`, :func:`symfish.swim.samples.failing`), with
the numbers a one-swim check gives. A cell that diverges is reported as failed with the reason (time
and state) and never stops the others.

:func:`sweep_chunk` returns, per row, the columns :data:`COLUMNS` and the
failure reasons (``None`` for a cell that swam).
"""

from __future__ import annotations

import numpy as np

from symfish.infra.errors import SimulationError
from symfish.studies.ore_result import FAILED, NO_BEATS, NOT_STEADY, STEADY
from symfish.swim import metrics as M
from symfish.swim.fish import build_fish
from symfish.swim.samples import failing
from symfish.swim.servo import ServoModel
from symfish.swim.settle import simulate_until_steady, swim_steady
from symfish.swim.simulate import SwimResult, build_integrator, result_from_outputs
from symfish.swim.steady import Steady, steady_states, window_speed

__all__ = ["sweep_chunk", "cell_metrics", "drive_saturated", "round_s", "COLUMNS", "SATURATION"]

#: the per-row numbers of a chunk: speed (m/s), mean positive servo power (W), tail excursion
#: (m), status code (ore_result), servo drive saturated in the measured beats (0/1), swum (s)
COLUMNS = ("speed", "power", "excursion", "status", "saturated", "swim_s")
#: a servo drive at this fraction of full (|u| = |τ/τ_stall + q̇/ω_noload|) counts as saturated
SATURATION = 1.0 - 1e-6


def drive_saturated(r: SwimResult, sel: np.ndarray, servo: ServoModel) -> bool:
    """True when some servo's drive ``|τ/τ_stall + q̇/ω_noload|`` reaches full (the DC-motor
    envelope of :class:`~symfish.swim.system.ServoModel`) at a selected sample."""
    nb = 3 if r.n_base == 3 else 6
    u = r.tau[sel] / np.asarray(servo.stall_torque_N_m) + r.dq[sel, nb:] / np.asarray(servo.no_load_speed_rad_s)
    return bool(np.abs(u).max(initial=0.0) >= SATURATION)


def round_s(spec) -> float:  # noqa: ANN001 - a SweepSpec
    """Simulated time per batched call (s): half the minimum swim."""
    return spec.duration_s / 2


def _status(v: Steady) -> int:
    return NO_BEATS if v.steady is None else (STEADY if v.steady else NOT_STEADY)


def cell_metrics(r: SwimResult, v: Steady, measure_s: float, servo: ServoModel) -> np.ndarray:
    """The :data:`COLUMNS` of one swim: over the rule's last window when it held both
    windows, else (too short, or f = 0) over the last ``measure_s``."""
    t0 = v.t_from_s if v.measured else float(r.t[-1]) - measure_s
    t1 = float(r.t[-1])
    sel = r.t >= t0 - 1e-9
    speed = v.speed_m_s if v.measured else window_speed(r.t, r.com, max(t0, r.t[0]), t1)
    if r.servo_work is not None:
        power = (r.servo_work[-1] - np.interp(t0, r.t, r.servo_work)) / (t1 - t0)
    else:
        power = float(np.mean(np.maximum(r.servo_power[sel], 0.0)))
    moved = np.hypot(*(r.xy[-1] - r.xy[sel][0])) > 0
    excursion = M.tail_excursion(r.tip[sel, :2], r.xy[sel]) if moved else 0.0
    return np.array([speed, power, excursion, _status(v), drive_saturated(r, sel, servo), t1])


def _failed(e: SimulationError, swum: float) -> tuple[np.ndarray, str]:
    return np.array([0.0, 0.0, 0.0, FAILED, 0.0, swum]), str(e)


def _one(spec, system, w: np.ndarray, choice, servo: ServoModel, f: float):  # noqa: ANN001
    try:
        r, v = simulate_until_steady(
            system,
            w,
            f,
            spec.duration_s,
            spec.max_duration_s,
            dt_s=spec.dt_s,
            output_dt_s=spec.output_dt_s,
            method=choice.method,
        )
    except SimulationError as e:
        return _failed(e, float("nan"))
    return cell_metrics(r, v, spec.measure_s, servo), None


def sweep_chunk(task: tuple) -> tuple[np.ndarray, list[str | None]]:
    """(n × len(COLUMNS)) numbers and n failure reasons of one chunk of rows: batched
    compiled calls (RK4 or Rosenbrock-W), or one CVODES swim per row for a fish too stiff for RK4.
    ``task`` is ``(spec, rows, StepChoice)``."""
    spec, W, choice = task
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, servo = fish.system, ServoModel.from_model(fish.model)
    i_f = system.frequency_index
    freq = [float(w[i_f]) if i_f is not None else 0.0 for w in W]
    if choice.method == "cvodes":
        cells = [_one(spec, system, w, choice, servo, f) for w, f in zip(W, freq, strict=True)]
        return np.array([c[0] for c in cells]), [c[1] for c in cells]
    return _batched(spec, system, servo, W, freq, choice)


def _batched(spec, system, servo, W, freq, choice):  # noqa: ANN001, ANN202
    n, M_ = W.shape[0], spec.chunk
    Wp = np.vstack([W, np.repeat(W[-1:], M_ - n, axis=0)]) if n < M_ else W
    P = np.stack([system.params(w) for w in Wp], axis=1)
    X = np.asarray(system.functions["initial"].map(M_)(np.zeros((system.n_base, M_)), P))
    Y0 = np.asarray(system.functions["output"].map(M_)(X, P))
    fn = build_integrator(system, round_s(spec), choice.dt_s, spec.output_dt_s, True, batch=M_, method=choice.method)
    first = np.vstack([Y0, np.zeros((1, M_))]).T[:, None, :]  # (cells × 1 × outputs + work)
    blocks: list[np.ndarray] = [first]
    out, why = np.zeros((n, len(COLUMNS))), [None] * n
    pending, work, swum = np.ones(n, bool), np.zeros(M_), 0.0
    while pending.any():
        Y, X = fn(X, P)
        Y, X = Y.full(), X.full()
        N = Y.shape[1] // M_
        swum = float(np.nanmax(Y[0, N - 1 :: N]))  # t, the same in every column
        Y3 = Y.reshape(Y.shape[0], M_, N)  # outputs × cells × samples
        Y3[-1] += work[:, None]
        work = Y3[-1, :, -1].copy()
        blocks.append(Y3.transpose(1, 2, 0))
        if swum >= spec.duration_s - 1e-9:
            blocks = [np.concatenate(blocks, axis=1)]  # cells × samples × (outputs + work)
            _judge(spec, system, servo, blocks[0][:n], freq, swum, pending, out, why)
    return out, why


def _judge(spec, system, servo, S, freq, swum, pending, out, why) -> None:  # noqa: ANN001
    """Measure and retire the pending cells of S that are steady, cannot be, failed, or hit the bound."""
    failed = failing(system, S)
    for i in np.flatnonzero(pending & failed):
        try:
            result_from_outputs(system, S[i, 1:].T, S[i, 0, :-1])
        except SimulationError as e:
            out[i], why[i] = _failed(e, swum)
            pending[i] = False
    ok = np.flatnonzero(pending)
    t = S[ok[0], :, 0] if ok.size else None
    verdicts = {}
    for f in sorted({freq[i] for i in ok}):
        group = [i for i in ok if freq[i] == f]
        com = S[group][:, :, system.output_slices["com"]]
        same_t = system.n_base == 3 and all(np.array_equal(S[i, :, 0], t) for i in group)
        vs = steady_states(t, com, f) if same_t else [_one_verdict(system, S[i], f) for i in group]
        verdicts.update(zip(group, vs, strict=True))
    for i, v in verdicts.items():
        if v.steady is not False or swum >= spec.max_duration_s - 1e-9:
            try:
                r = result_from_outputs(system, S[i, 1:].T, S[i, 0, :-1])
            except SimulationError as e:
                out[i], why[i] = _failed(e, swum)
            else:
                out[i] = cell_metrics(r, v, spec.measure_s, servo)
            pending[i] = False


def _one_verdict(system, samples: np.ndarray, f: float) -> Steady:  # noqa: ANN001
    return swim_steady(result_from_outputs(system, samples[1:].T, samples[0, :-1]), f)
