"""Run a swim: the step chosen from the model, the rollout in checked chunks, the result.

:func:`simulate` runs one swim: the step is chosen from the model
(:func:`symfish.swim.step_choice.choose_step`; ``dt_s`` is an upper bound; a fish
too stiff for RK4 is integrated by CVODES, :func:`symfish.swim.integrator.cvodes_chunk`), the
rollout runs in chunks of at most ``CHUNK_SAMPLES`` samples of the compiled swim
(:func:`symfish.swim.integrator.build_integrator`), checked as they
come (:func:`symfish.swim.samples.check_samples`), so a diverging swim stops early, and a swim keeps
at most ``MAX_SAMPLES`` samples — a longer one is refused up front. A swim that
goes non-finite, faster than ``max_speed`` or, on a 6-DOF base, near pitch ±90°
raises :class:`~symfish.infra.errors.SimulationError` naming the model, family,
time and state (no NaN is ever returned). :func:`simulate_batch` runs a grid of
parameter sets in one mapped call.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from symfish.infra.errors import SimulationError
from symfish.swim.integrator import build_integrator, cvodes_chunk
from symfish.swim.result import SwimResult
from symfish.swim.result import truncate_at_target as truncate_at_target
from symfish.swim.samples import MAX_SAMPLES as MAX_SAMPLES
from symfish.swim.samples import PITCH_LIMIT_RAD as PITCH_LIMIT_RAD
from symfish.swim.samples import check_samples, result_from_outputs, result_from_samples, sample_count
from symfish.swim.step_choice import RK4_FLOOR_S, RK4_FLOOR_VM_S, StepChoice, choose_step
from symfish.swim.swimmer import SwimSystem

#: what this module defines; the names it had before the split (``SwimResult``,
#: ``build_integrator``, ``result_from_outputs``, ``sample_count``, …) are still importable from it
__all__ = ["CHUNK_SAMPLES", "rollout", "simulate", "simulate_batch", "step_for"]

#: Samples per compiled call of a chunked rollout.
CHUNK_SAMPLES = 2000


def step_for(
    system: SwimSystem, p: np.ndarray, dt_s: float, output_dt_s: float, method: str = "auto", compiled: bool = True
) -> StepChoice:
    """The step to use: chosen from the model (``method="auto"``, ``dt_s`` a bound) or as given."""
    if method == "auto":
        return choose_step(system, p, dt_s, output_dt_s, RK4_FLOOR_S if compiled else RK4_FLOOR_VM_S)
    K = max(1, round(output_dt_s / dt_s))
    return StepChoice(method, output_dt_s / K, K, float("nan"))


def _cvodes_blocks(
    system: SwimSystem, p: np.ndarray, x: np.ndarray, n_samples: int, choice: StepChoice, chunk: int
) -> Iterator[np.ndarray]:
    nc = min(n_samples, chunk)
    F = cvodes_chunk(system, choice.per_sample * choice.dt_s, nc, choice.dt_s)
    out = system.functions["output"].map(nc)
    left = n_samples
    while left > 0:
        try:
            r = F(x0=x, p=p)
        except RuntimeError as e:
            fam = f", {system.family}" if system.family else ""
            raise SimulationError(
                f"the swim of {system.model_name} ({system.mode} mode{fam}) failed in CVODES "
                f"after t = {x[0]:.4g} s; state there: {np.array2string(x, precision=4)} "
                f"({str(e).splitlines()[0][:120]})"
            ) from None
        xf = np.asarray(r["xf"])
        Y = np.vstack([np.asarray(out(xf, np.repeat(p[:, None], nc, axis=1))), np.asarray(r["qf"])]).T[: min(nc, left)]
        x = xf[:, -1].copy()
        left -= Y.shape[0]
        yield Y


def rollout(
    system: SwimSystem,
    p: np.ndarray,
    x0: np.ndarray,
    n_samples: int,
    choice: StepChoice,
    compiled: bool = True,
    chunk: int = CHUNK_SAMPLES,
) -> Iterator[np.ndarray]:
    """Output blocks (samples × (n_y + 1), the last column the servo work since x0, J) of a swim.

    Runs ``n_samples`` samples in compiled chunks of at most ``chunk``;
    each block is checked for divergence before it is yielded.
    """
    if choice.method == "cvodes":
        work = 0.0
        for Y in _cvodes_blocks(
            system, np.asarray(p, dtype=float), np.asarray(x0, dtype=float).ravel(), n_samples, choice, chunk
        ):
            check_samples(system, Y, 50.0)
            Y[:, -1] += work
            work = float(Y[-1, -1])
            yield Y
        return
    n_chunks = max(1, math.ceil(n_samples / chunk))
    nc = math.ceil(n_samples / n_chunks)
    fn = build_integrator(
        system,
        nc * choice.per_sample * choice.dt_s,
        choice.dt_s,
        choice.per_sample * choice.dt_s,
        compiled,
        method=choice.method,
    )
    # Called through a buffer: CasADi reads x, p and writes y, x_end in these arrays' memory
    # (y column-major = an (N, n_y + 1) C array), with no DM round trip (~9 ms per 60 s swim).
    x = np.array(x0, dtype=float).ravel()
    pv = np.array(p, dtype=float).ravel()  # copies: the caller may change p while this runs
    y, x_end = np.empty((fn.size2_out(0), fn.size1_out(0))), np.empty(fn.size1_out(1))
    buf, call = fn.buffer()
    for i, a in enumerate((x, pv)):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate((y, x_end)):
        buf.set_res(i, memoryview(a))
    work, left = 0.0, n_samples
    while left > 0:
        call()
        Y = y[: min(nc, left)].copy()
        check_samples(system, Y, 50.0)
        Y[:, -1] += work
        work = float(Y[-1, -1])
        x[:] = x_end
        left -= Y.shape[0]
        yield Y


def simulate(
    system: SwimSystem,
    wave_params: np.ndarray | list[float],
    duration_s: float,
    *,
    pose: tuple[float, ...] | None = None,
    dt_s: float = 1e-3,
    output_dt_s: float = 0.01,
    compiled: bool = True,
    method: str = "auto",
) -> SwimResult:
    """One swim of ``duration_s`` s from ``pose`` (base coordinates, default 0) at rest.

    ``dt_s`` bounds the step (``method="auto"``, the default) or is the step
    of ``method`` ("rk4"; "cvodes": its bound); samples every ``output_dt_s``
    (rounded to a whole number of steps).
    """
    p = system.params(wave_params)
    n = sample_count(duration_s, output_dt_s)
    choice = step_for(system, p, dt_s, output_dt_s, method, compiled)
    pose_v = np.zeros(system.n_base) if pose is None else np.asarray(pose, dtype=float)
    x0 = np.asarray(system.functions["initial"](pose_v, p)).ravel()
    y0 = np.asarray(system.functions["output"](x0, p)).ravel()
    Y, row = None, 1
    for block in rollout(system, p, x0, n, choice, compiled):  # each block checked as it comes
        if Y is None:
            # the samples one after another, the initial one first (its servo work 0), columns
            # contiguous as result_from_outputs leaves them: one copy of each block, not three
            Y = np.empty((n + 1, block.shape[1]), order="F")
            Y[0, : y0.size], Y[0, y0.size :] = y0, 0.0
        Y[row : row + block.shape[0]] = block
        row += block.shape[0]
    check_samples(system, Y[:1], 50.0)  # the initial sample (rollout checked the others)
    meta = {"method": choice.method, "dt_s": choice.dt_s, "stiffness_per_s": choice.stiffness_per_s}
    return result_from_samples(system, Y, meta=meta, check=False)


def simulate_batch(
    system: SwimSystem,
    wave_params: np.ndarray,
    duration_s: float,
    *,
    dt_s: float = 5e-3,
    output_dt_s: float = 0.05,
    compiled: bool = True,
    method: str = "rk4",
) -> list[SwimResult]:
    """Swims for each row of ``wave_params`` (M × n_wave) in one mapped call, from rest at 0."""
    W = np.atleast_2d(np.asarray(wave_params, dtype=float))
    M = W.shape[0]
    P = np.stack([system.params(w) for w in W], axis=1)
    init = system.functions["initial"].map(M)
    X0 = np.asarray(init(np.zeros((system.n_base, M)), P))
    fn = build_integrator(system, duration_s, dt_s, output_dt_s, compiled, batch=M, method=method)
    Y, _ = fn(X0, P)
    Y = np.asarray(Y)
    N = Y.shape[1] // M
    Y0 = np.asarray(system.functions["output"].map(M)(X0, P))
    return [result_from_outputs(system, Y[:, i * N : (i + 1) * N], Y0[:, i]) for i in range(M)]
