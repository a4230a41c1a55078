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

:func:`sweep_chunk` returns, per row, the columns :data:`~symfish.studies.ore_metrics.COLUMNS` and the
failure reasons (``None`` for a cell that swam).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from symfish.compile.lanes import LaneRollout
from symfish.infra.errors import SimulationError
from symfish.studies.ore_metrics import COLUMNS, cell_metrics, swims_metrics
from symfish.studies.ore_result import FAILED
from symfish.swim.fish import build_fish
from symfish.swim.integrator import build_lane_swim
from symfish.swim.samples import failing, result_from_samples
from symfish.swim.servo import ServoModel
from symfish.swim.settle import simulate_until_steady, swim_steady
from symfish.swim.simulate import build_integrator
from symfish.swim.steady import Steady, steady_states
from symfish.swim.step_choice import StepChoice

__all__ = ["sweep_chunk", "chunk_swim", "cautious_step", "round_s"]


def round_s(spec) -> float:  # noqa: ANN001 - a SweepSpec
    """Simulated time per batched call (s): half the minimum swim."""
    return spec.duration_s / 2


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


def cautious_step(choices: Sequence[StepChoice]) -> StepChoice:
    """One step for cells whose rows chose ``choices``: the most cautious (CVODES if any
    chose it; RK4 at the smallest RK4 step if any chose RK4, its step not depending on the
    beat; else the smallest ROS34PW2 step)."""
    for method in ("cvodes", "rosw", "rk4"):
        picked = [c for c in choices if c.method == method]
        if method == "rosw" and picked and len(picked) < len(choices):
            continue  # RK4 at some rows: RK4 at all
        if picked:
            return min(picked, key=lambda c: c.dt_s)
    raise AssertionError(choices)


def sweep_chunk(task: tuple) -> tuple[np.ndarray, list[str | None]]:
    """(n × len(COLUMNS)) numbers and n failure reasons of one chunk of rows: batched
    compiled calls (RK4 or Rosenbrock-W, each row at its own step), or one CVODES swim per row
    for a fish too stiff for RK4. ``task`` is ``(spec, rows, steps)``: a StepChoice per row, or
    one for all."""
    spec, W, choices = task
    choices = [choices] * len(W) if isinstance(choices, StepChoice) else list(choices)
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, servo = fish.system, ServoModel.from_model(fish.model)
    i_f = system.frequency_index
    freq = [float(w[i_f]) if i_f is not None else 0.0 for w in W]
    if cautious_step(choices).method == "cvodes":
        one = cautious_step(choices)
        cells = [_one(spec, system, w, one, servo, f) for w, f in zip(W, freq, strict=True)]
        return np.array([c[0] for c in cells]), [c[1] for c in cells]
    return _batched(spec, system, servo, W, freq, choices)


def chunk_swim(system, spec, choice):  # noqa: ANN001, ANN201 - SwimSystem, SweepSpec, StepChoice
    """The compiled swim of one round of a chunk: ``swim(X (n_x × chunk), P) → (Y (chunk ×
    samples × n_y + 1), X_end)``, the cells as SIMD lanes of one kernel
    (:func:`symfish.swim.integrator.build_lane_swim`), or where that kernel cannot be built
    CasADi's ``map`` of the scalar swim. Built once per system (``run_sweep`` builds it in the
    parent, so forked workers reuse it)."""
    lanes = build_lane_swim(system, round_s(spec), choice.dt_s, spec.output_dt_s, choice.method)
    if lanes is not None:
        return lanes
    M_ = spec.chunk
    fn = build_integrator(system, round_s(spec), choice.dt_s, spec.output_dt_s, True, batch=M_, method=choice.method)

    def swim(X: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Y, X_end = fn(X, P)
        Y = Y.full()
        return Y.reshape(Y.shape[0], M_, Y.shape[1] // M_).transpose(1, 2, 0), X_end.full()

    return swim


def _batched(spec, system, servo, W, freq, choices):  # noqa: ANN001, ANN202
    steps = sorted({(c.method, c.dt_s) for c in choices})  # one kernel each (choices differ in stiffness too)
    fns = [chunk_swim(system, spec, StepChoice(m, dt, 0, math.nan)) for m, dt in steps]
    lanes = all(isinstance(fn, LaneRollout) for fn in fns)  # any number of cells per call
    if not lanes:  # CasADi's map: one step for the whole chunk
        fns = [chunk_swim(system, spec, cautious_step(choices))]
    kind = np.array([steps.index((c.method, c.dt_s)) if lanes else 0 for c in choices])
    n = W.shape[0]
    M_ = n if lanes else spec.chunk
    Wp = np.vstack([W, np.repeat(W[-1:], M_ - n, axis=0)]) if n < M_ else W
    P = np.stack([system.params(w) for w in Wp], axis=1)
    X = np.asarray(system.functions["initial"].map(M_)(np.zeros((system.n_base, M_)), P))
    Y0 = np.asarray(system.functions["output"].map(M_)(X, P))
    S = np.zeros((n, 1, Y0.shape[0] + 1))  # cells × samples × (outputs + work), grown once below
    S[:, 0, :-1] = Y0.T[:n]
    out, why = np.zeros((n, len(COLUMNS))), [None] * n
    pending, failed, got = np.ones(n, bool), failing(system, S), 1  # the initial sample too
    while pending.any():
        calls = []  # (cells, their samples this round): with lanes only the pending cells swim on
        if lanes:
            for g, fn in enumerate(fns):
                live = np.flatnonzero(pending & (kind == g))
                if live.size:
                    Y, X[:, live] = fn(X[:, live], P[:, live])  # cells × samples × (outputs + work)
                    calls.append((live, Y))
        else:
            Y, X = fns[0](X, P)
            calls.append((np.arange(n), Y[:n]))
        width = calls[0][1].shape[1]
        if got + width > S.shape[1]:  # room for every round up to the bound (one more: rounding)
            rounds = math.ceil(spec.max_duration_s / round_s(spec) - 1e-9) + 1
            grown = np.empty((n, S.shape[1] + rounds * width, S.shape[2]))  # only what is swum is written
            grown[:, : S.shape[1]] = S
            S = grown
        swum = 0.0
        for rows, block in calls:
            if block.shape[1] != width:
                raise AssertionError("the chunk's kernels sample a round differently")
            block[:, :, -1] += S[rows, got - 1, -1][:, None]  # the work since the swim's start
            S[rows, got : got + width] = block
            failed[rows] |= failing(system, block)
            swum = max(swum, float(np.nanmax(block[:, -1, 0])))  # t, the same in every cell
        got += width
        if swum >= spec.duration_s - 1e-9:
            _judge(spec, system, servo, S[:, :got], freq, kind, swum, pending, failed, out, why)
    return out, why


def _judge(spec, system, servo, S, freq, kind, swum, pending, failed, out, why) -> None:  # noqa: ANN001
    """Measure and retire the pending cells of S that are steady, cannot be, failed (``failed``:
    :func:`~symfish.swim.samples.failing` on their samples so far), or hit the bound; the cells
    of one frequency and step (``kind``) judged together."""
    for i in np.flatnonzero(pending & failed):
        try:
            result_from_samples(system, S[i])
        except SimulationError as e:
            out[i], why[i] = _failed(e, swum)
            pending[i] = False
    ok = np.flatnonzero(pending)
    for f, g in sorted({(freq[i], kind[i]) for i in ok}):
        group = [i for i in ok if freq[i] == f and kind[i] == g]
        t = S[group[0], :, 0]
        com = S[group, :, system.output_slices["com"]]
        same_t = system.n_base == 3 and bool((S[group, :, 0] == t).all())
        vs = steady_states(t, com, f) if same_t else [_one_verdict(system, S[i], f) for i in group]
        done = [k for k, v in enumerate(vs) if v.steady is not False or swum >= spec.max_duration_s - 1e-9]
        if done:  # the samples passed ``failing`` already
            rows = [group[k] for k in done]
            out[rows] = swims_metrics(system, S[rows], [vs[k] for k in done], spec.measure_s, servo)
            pending[rows] = False


def _one_verdict(system, samples: np.ndarray, f: float) -> Steady:  # noqa: ANN001
    return swim_steady(result_from_samples(system, samples, check=False), f)
