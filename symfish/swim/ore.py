"""Operating-region maps (SPEC §7): forward speed over tail-beat frequency × wavelength.

Every grid point is a servo-driven swim (:mod:`symfish.swim.system`,
``mode="torque"``, so the servos' torque–speed envelope shapes the map) of
``duration_s`` from rest; its speed is the COM's net displacement over the
last ``measure_s`` divided by that time. Wavelength is in body lengths
(``k = 2π/(λ L)``); the envelope is the family's with the paper's
coefficients (c1 = 0.002, c2 = 0.00835), scaled to ``tail_amplitude_L``
(see :mod:`symfish.swim.fish`).

The grid is cut into chunks of ``chunk`` parameter sets; each chunk is one
call of a compiled, ``map``-batched swim function, and the chunks run on an
:mod:`symfish.executor` (local processes by default, or Dask distributed).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from symfish.executor import Executor, get_executor
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import build_integrator, result_from_outputs

__all__ = ["SweepSpec", "ORESweep", "run_sweep", "sweep_chunk", "sweep_params"]


@dataclass(frozen=True)
class SweepSpec:
    """What every grid point shares: model, family, envelope, swim length (s), step (s)."""

    model: str = "paper_fish"
    family: str = "lh-quadratic"
    params: tuple[tuple[str, float], ...] = (("c1", 0.002), ("c2", 0.00835))
    tail_amplitude_L: float | None = 0.1
    duration_s: float = 10.0
    measure_s: float = 4.0
    dt_s: float = 0.01
    output_dt_s: float = 0.1
    chunk: int = 50


@dataclass(frozen=True)
class ORESweep:
    """``speed[i, j]`` (m/s) at ``wavelength_L[i]`` (body lengths) and ``f_hz[j]`` (Hz)."""

    f_hz: np.ndarray
    wavelength_L: np.ndarray
    speed: np.ndarray
    spec: SweepSpec
    meta: dict = field(default_factory=dict, compare=False)

    def peak(self) -> tuple[float, float, float]:
        """(f Hz, λ body lengths, U m/s) of the fastest grid point."""
        i, j = np.unravel_index(int(np.argmax(self.speed)), self.speed.shape)
        return float(self.f_hz[j]), float(self.wavelength_L[i]), float(self.speed[i, j])


def sweep_params(spec: SweepSpec, f_hz: np.ndarray, wavelength_L: np.ndarray) -> np.ndarray:
    """Wave parameter vectors (nλ·nf × n_wave), λ-major, for the scaled family."""
    fish = build_fish(spec.model, spec.family, mode="torque")
    ref = wave_params(fish.model, SwimWave(spec.family, 1.0, 1.0, spec.tail_amplitude_L,
                                       dict(spec.params)))
    from symfish.waves import get_family

    names = list(get_family(spec.family).param_names)
    L = fish.model.body_length_m
    rows = []
    for lam in wavelength_L:
        for f in f_hz:
            row = ref.copy()
            if "f" in names:
                row[names.index("f")] = f
            if "k" in names:
                row[names.index("k")] = 2 * math.pi / (lam * L)
            rows.append(row)
    return np.array(rows)


def sweep_chunk(task: tuple[SweepSpec, np.ndarray]) -> np.ndarray:
    """Speeds (m/s) of one chunk of parameter rows: one batched compiled call."""
    spec, W = task
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, M = fish.system, spec.chunk
    n = W.shape[0]
    Wp = np.vstack([W, np.repeat(W[-1:], M - n, axis=0)]) if n < M else W
    P = np.stack([system.params(w) for w in Wp], axis=1)
    X0 = np.asarray(system.functions["initial"].map(M)(np.zeros((system.n_base, M)), P))
    fn = build_integrator(system, spec.duration_s, spec.dt_s, spec.output_dt_s, True, batch=M)
    Y = np.asarray(fn(X0, P)[0])
    N = Y.shape[1] // M
    Y0 = np.asarray(system.functions["output"].map(M)(X0, P))
    out = np.empty(n)
    for i in range(n):
        r = result_from_outputs(system, Y[:, i * N:(i + 1) * N], Y0[:, i])
        t0 = r.t[-1] - spec.measure_s
        k = int(np.searchsorted(r.t, t0))
        out[i] = float(np.hypot(*(r.com[-1] - r.com[k]))) / (r.t[-1] - r.t[k])
    return out


def run_sweep(f_hz: Sequence[float] | None = None, wavelength_L: Sequence[float] | None = None,
              out_dir: str | Path | None = None, *, spec: SweepSpec | None = None,
              executor: Executor | None = None, scheduler: str | None = None,
              progress: bool = False) -> ORESweep:
    """Forward speed over the grid (defaults: 50 TBFs in 0–2.8 Hz × 50 λ in 1.2–2.2 L).

    ``scheduler`` (``tcp://host:port``) runs the chunks on Dask; otherwise
    ``executor`` or a local process pool. Writes ``ore.csv``, ``ore_map.png``
    and ``ore_lines.png`` into ``out_dir`` when given.
    """
    import time

    spec = spec or SweepSpec()
    f = np.linspace(0.0, 2.8, 50) if f_hz is None else np.asarray(f_hz, dtype=float)
    lam = np.linspace(1.2, 2.2, 50) if wavelength_L is None else np.asarray(wavelength_L, float)
    W = sweep_params(spec, f, lam)
    fish = build_fish(spec.model, spec.family, mode="torque")
    build_integrator(fish.system, spec.duration_s, spec.dt_s, spec.output_dt_s, True,
                     batch=spec.chunk)  # compile once in the parent; forked workers reuse it
    tasks = [(spec, W[i:i + spec.chunk]) for i in range(0, len(W), spec.chunk)]
    ex = executor or get_executor(scheduler)
    t0 = time.perf_counter()
    from rich.progress import Progress

    try:
        with Progress(disable=not progress, transient=True) as bar:
            task = bar.add_task(f"ORE sweep: {len(W)} swims on {ex!r}", total=len(W))
            parts = []
            for part in ex.imap(sweep_chunk, tasks):
                parts.append(part)
                bar.advance(task, len(part))
    finally:
        if executor is None and hasattr(ex, "close"):
            ex.close()  # a client opened here is closed here
    wall = time.perf_counter() - t0
    speed = np.concatenate(parts).reshape(len(lam), len(f))
    sweep = ORESweep(f, lam, speed, spec, {"wall_s": wall, "executor": repr(ex), "swims": len(W)})
    if out_dir is not None:
        from symfish.swim.ore_plots import write_sweep

        write_sweep(sweep, Path(out_dir))
    return sweep
