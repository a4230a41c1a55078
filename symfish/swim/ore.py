"""Operating-region maps (SPEC §7): forward speed over tail-beat frequency × wavelength.

Every grid point is a servo-driven swim (:mod:`symfish.swim.system`,
``mode="torque"``, so the servos' torque–speed envelope shapes the map) of
``duration_s`` from rest; its speed is the COM's net displacement over the
last ``measure_s`` divided by that time. Wavelength is in body lengths
(``k = 2π/(λ L)``); the envelope is by default that of
:data:`symfish.waves.DEFAULT_WAVE` (the paper's lh-cubic, c1 = 0.002,
c2 = 0.00835, c3 = 0.346) as given, or scaled to ``tail_amplitude_L``
(see :mod:`symfish.swim.fish`). ``family="lh-quadratic"``,
``params=(("c1", 0.002), ("c2", 0.00835))``, ``tail_amplitude_L=0.1`` is the
setting of SPEC §7 with the envelope raised to a 0.1 L tail amplitude.

The grid is cut into chunks of ``chunk`` parameter sets; each chunk is one
call of a compiled, ``map``-batched swim function, and the chunks run on an
:mod:`symfish.executor` (local processes by default, or Dask distributed).
``dt_s`` bounds the step: :func:`sweep_step` picks, from the model, the
largest RK4 step stable at the grid's lowest and highest frequency (9.1 ms
under the default 10 ms bound for the paper fish, 2.8 ms for ``fish_4link``);
a fish too stiff for RK4 is swum point by point with CVODES.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
from rich.progress import Progress

from symfish.errors import SimulationError
from symfish.executor import Executor, get_executor
from symfish.fileset import remove_stale
from symfish.swim import metrics as M
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.ore_plots import write_sweep
from symfish.swim.ore_result import ORESweep, SweepSpec
from symfish.swim.simulate import SwimResult, build_integrator, result_from_outputs, sample_count, simulate
from symfish.swim.step import StepChoice, choose_step
from symfish.waves import get_family

__all__ = ["SweepSpec", "ORESweep", "run_sweep", "sweep_chunk", "sweep_params", "grid_metrics",
           "sweep_step"]


def sweep_params(spec: SweepSpec, f_hz: np.ndarray, wavelength_L: np.ndarray) -> np.ndarray:
    """Wave parameter vectors (nλ·nf × n_wave), λ-major, for the scaled family."""
    fish = build_fish(spec.model, spec.family, mode="torque")
    ref = wave_params(fish.model, SwimWave(spec.family, 1.0, 1.0, spec.tail_amplitude_L,
                                       dict(spec.params)))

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


def _window(r: SwimResult, measure_s: float) -> tuple[float, float, float]:
    """(speed m/s, mean positive servo power W, tail excursion m) over the last ``measure_s``.

    The power is the servo work integrated at the simulation rate over the window.
    """
    k = int(np.searchsorted(r.t, r.t[-1] - measure_s))
    speed = float(np.hypot(*(r.xy[-1] - r.xy[k]))) / (r.t[-1] - r.t[k])  # seen from above
    if r.servo_work is not None:
        power = float(r.servo_work[-1] - r.servo_work[k]) / (r.t[-1] - r.t[k])
    else:
        power = float(np.mean(np.maximum(r.servo_power[k:], 0.0)))
    moved = np.hypot(*(r.xy[-1] - r.xy[k])) > 0
    excursion = M.tail_excursion(r.tip[k:, :2], r.xy[k:]) if moved else 0.0
    return speed, power, excursion


def sweep_step(spec: SweepSpec, W: np.ndarray) -> StepChoice:
    """The step of the whole grid: the smallest chosen at the rows of lowest and highest f."""
    system = build_fish(spec.model, spec.family, mode="torque").system
    sample_count(spec.duration_s, spec.output_dt_s)
    i = system.frequency_index
    rows = [W[int(np.argmin(W[:, i]))], W[int(np.argmax(W[:, i]))]] if i is not None else [W[0]]
    choices = [choose_step(system, system.params(w), spec.dt_s, spec.output_dt_s) for w in rows]
    return min(choices, key=lambda c: (c.method == "rk4", c.dt_s))


def sweep_chunk(task: tuple) -> np.ndarray:
    """(n × 3) speed (m/s), mean servo power (W), tail excursion (m) of one chunk of rows:
    one batched compiled call (RK4), or one CVODES swim per row for a fish too stiff for RK4.
    ``task`` is ``(spec, rows)`` or ``(spec, rows, StepChoice)``."""
    spec, W = task[0], task[1]
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, M = fish.system, spec.chunk
    choice = task[2] if len(task) > 2 else sweep_step(spec, W)
    n = W.shape[0]
    if choice.method != "rk4":
        return np.array([_window(simulate(system, w, spec.duration_s, dt_s=spec.dt_s,
                                          output_dt_s=spec.output_dt_s, method=choice.method),
                                 spec.measure_s) for w in W])
    Wp = np.vstack([W, np.repeat(W[-1:], M - n, axis=0)]) if n < M else W
    P = np.stack([system.params(w) for w in Wp], axis=1)
    X0 = np.asarray(system.functions["initial"].map(M)(np.zeros((system.n_base, M)), P))
    fn = build_integrator(system, spec.duration_s, choice.dt_s, spec.output_dt_s, True, batch=M)
    Y = np.asarray(fn(X0, P)[0])
    N = Y.shape[1] // M
    Y0 = np.asarray(system.functions["output"].map(M)(X0, P))
    out = np.empty((n, 3))
    for i in range(n):
        try:
            r = result_from_outputs(system, Y[:, i * N:(i + 1) * N], Y0[:, i])
        except SimulationError as e:
            raise SimulationError(f"sweep point {_point(system, W[i])}: {e}") from None
        out[i] = _window(r, spec.measure_s)
    return out


def _point(system, w: np.ndarray) -> str:  # noqa: ANN001
    i = system.frequency_index
    return f"f = {w[i]:.4g} Hz" if i is not None else "the gait"


def grid_metrics(f_hz: np.ndarray, wavelength_m: np.ndarray, speed: np.ndarray,
                 excursion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Strouhal number and Lighthill efficiency ([λ, f] arrays); 0 where the fish does not swim."""
    st, eta = np.zeros_like(speed), np.zeros_like(speed)
    for i, lam in enumerate(wavelength_m):
        for j, f in enumerate(f_hz):
            if f > 0 and speed[i, j] > 1e-6:
                st[i, j] = M.strouhal(f, excursion[i, j], speed[i, j])
                eta[i, j] = M.lighthill_efficiency(speed[i, j], f, lam)
    return st, eta


def run_sweep(f_hz: Sequence[float] | None = None, wavelength_L: Sequence[float] | None = None,
              out_dir: str | Path | None = None, *, spec: SweepSpec | None = None,
              executor: Executor | None = None, scheduler: str | None = None,
              progress: bool = False, formats: Sequence[str] = ("csv",),
              command: str | None = None) -> ORESweep:
    """Forward speed, power, St, efficiency over the grid (defaults: 50 TBFs in 0–2.8 Hz × 50 λ in 1.2–2.2 L).

    ``scheduler`` (``tcp://host:port``) runs the chunks on Dask; otherwise
    ``executor`` or a local process pool. Writes ``ore.csv`` and/or ``ore.nc``
    (``formats``), ``ore_map.png`` and ``ore_lines.png`` into ``out_dir`` when
    given, as one set (:mod:`symfish.fileset`); ``sweep.files`` lists them.
    ``command`` is recorded in the NetCDF file (default: this process's).
    """
    spec = spec or SweepSpec()
    if out_dir is not None:
        remove_stale(out_dir, "ore")  # left by a killed sweep: gone before this one starts
    f = np.linspace(0.0, 2.8, 50) if f_hz is None else np.asarray(f_hz, dtype=float)
    lam = np.linspace(1.2, 2.2, 50) if wavelength_L is None else np.asarray(wavelength_L, float)
    W = sweep_params(spec, f, lam)
    fish = build_fish(spec.model, spec.family, mode="torque")
    choice = sweep_step(spec, W)
    if choice.method == "rk4":  # compile once in the parent; forked workers reuse it
        build_integrator(fish.system, spec.duration_s, choice.dt_s, spec.output_dt_s, True,
                         batch=spec.chunk)
    tasks = [(spec, W[i:i + spec.chunk], choice) for i in range(0, len(W), spec.chunk)]
    ex = executor or get_executor(scheduler)
    t0 = time.perf_counter()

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
    grid = np.concatenate(parts).reshape(len(lam), len(f), 3)
    speed, power, excursion = grid[..., 0], grid[..., 1], grid[..., 2]
    st, eta = grid_metrics(f, lam * fish.model.body_length_m, speed, excursion)
    sweep = ORESweep(f, lam, speed, spec, {"wall_s": wall, "executor": repr(ex), "swims": len(W),
                                           "method": choice.method, "dt_s": choice.dt_s},
                     power=power, strouhal=st, efficiency=eta)
    if out_dir is not None:
        files = write_sweep(sweep, Path(out_dir), formats, model=fish.model, command=command)
        sweep = replace(sweep, files=tuple(files))
    return sweep
