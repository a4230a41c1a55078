"""A swim from rest continued until it is steady (:mod:`symfish.swim.steady`), within a bound.

:func:`simulate_until_steady` rolls the swim out in chunks of
:data:`STEADY_CHUNK` samples (one compiled chunk serves every duration) and
applies the rule after each chunk from the minimum duration on; it stops at the first
steady check, at once where the rule does not apply (f = 0), or at
``max_duration_s``. The trajectory is the one :func:`~symfish.swim.simulate.simulate`
gives for the same length (the same steps, handed on from chunk to chunk).
"""

from __future__ import annotations

import numpy as np

from symfish.infra.errors import BadValue, SimulationError
from symfish.swim.result import SwimResult
from symfish.swim.samples import result_from_outputs, sample_count
from symfish.swim.simulate import rollout, step_for
from symfish.swim.steady import Steady, steady_state
from symfish.swim.swimmer import SwimSystem

__all__ = ["simulate_until_steady", "swim_steady", "STEADY_CHUNK"]

#: samples per compiled call of a swim continued until steady (5 s at the usual 10 ms samples)
STEADY_CHUNK = 500


def swim_steady(result: SwimResult, f_hz: float) -> Steady:
    """The rule on a sampled swim: its COM path, and on a 6-DOF base its pitch and roll."""
    att = result.q[:, 4:6] if result.n_base == 6 else None
    return steady_state(result.t, result.com, f_hz, att)


def simulate_until_steady(
    system: SwimSystem,
    wave_params: np.ndarray,
    f_hz: float,
    min_duration_s: float,
    max_duration_s: float,
    *,
    pose: tuple[float, ...] | None = None,
    dt_s: float = 1e-3,
    output_dt_s: float = 0.01,
    compiled: bool = True,
    method: str = "auto",
) -> tuple[SwimResult, Steady]:
    """Swim at least ``min_duration_s`` and until steady or ``max_duration_s`` (s); the swim
    and the rule's verdict on it. SimulationError when the bound is below the minimum."""
    if not max_duration_s >= min_duration_s:
        raise SimulationError(
            "the longest swim must not be shorter than the shortest",
            [BadValue("max_duration_s", max_duration_s, f"≥ the minimum duration {min_duration_s:g} s")],
        )
    p = system.params(wave_params)
    n_min = sample_count(min_duration_s, output_dt_s)
    n_max = sample_count(max_duration_s, output_dt_s)
    chunk = STEADY_CHUNK
    n_total = -(-n_max // chunk) * chunk  # whole chunks: one compiled chunk length
    choice = step_for(system, p, dt_s, output_dt_s, method, compiled)
    pose_v = np.zeros(system.n_base) if pose is None else np.asarray(pose, dtype=float)
    x0 = np.asarray(system.functions["initial"](pose_v, p)).ravel()
    y0 = np.asarray(system.functions["output"](x0, p)).ravel()
    meta = {"method": choice.method, "dt_s": choice.dt_s, "stiffness_per_s": choice.stiffness_per_s}
    blocks: list[np.ndarray] = []
    got = 0
    for Y in rollout(system, p, x0, n_total, choice, compiled, chunk=chunk):
        blocks.append(Y[: n_max - got])
        got += len(blocks[-1])
        if got < n_min:
            continue
        r = result_from_outputs(system, np.vstack(blocks).T, y0, meta=meta)
        verdict = swim_steady(r, f_hz)
        if verdict.steady is not False or got >= n_max:
            break
    return r, verdict
