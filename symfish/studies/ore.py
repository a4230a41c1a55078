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

The grid is cut into chunks of ``chunk`` parameter sets (by step, frequency-major within one:
:func:`chunk_order`); each chunk's
cells swim as the SIMD lanes of one compiled kernel (:mod:`symfish.studies.ore_cells`),
and the chunks run on an :mod:`symfish.infra.executor` (local processes by default, or
Dask distributed). ``dt_s`` bounds the step: :func:`sweep_steps` picks, from the model,
one per band of frequency × wavelength (:data:`STEP_BANDS`): the step
:func:`~symfish.swim.step_choice.choose_step` takes at the band's highest frequency and shortest
wave (and the first band's also at the grid's lowest frequency) — RK4 at its largest stable
step that passes its accuracy pilot (:func:`~symfish.swim.pilot.pilot_error`), or ROS34PW2
where RK4's is set by the stiffness (its pilot's step: 10 ms for the paper fish;
``fish_4link`` on the default 50 × 50 grid 10–19 steps per 0.1 s sample from band to band,
19 at the highest beats with λ ≤ 1.23 L);
a fish too stiff for both is swum point by point with CVODES. :func:`sweep_step` is the
one step of the whole grid (its lowest and highest frequency).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
from rich.progress import Progress

from symfish.compile.lanes import LaneRollout
from symfish.infra.caches import Memo
from symfish.infra.errors import BadValue, SimulationError
from symfish.infra.executor import Executor, LocalExecutor, get_executor
from symfish.infra.fileset import remove_stale
from symfish.studies.ore_cells import cautious_step, chunk_swim, round_s, sweep_chunk
from symfish.studies.ore_plots import write_sweep
from symfish.studies.ore_result import ORESweep, SweepSpec
from symfish.swim import metrics as M
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.integrator import build_lane_swim, lane_swim_missing, lane_swims_built
from symfish.swim.simulate import sample_count
from symfish.swim.step_choice import StepChoice, choose_step
from symfish.waves import FREQUENCY, WAVE_NUMBER, get_family

__all__ = [
    "ORESweep",
    "run_sweep",
    "sweep_chunk",
    "sweep_params",
    "grid_metrics",
    "sweep_step",
    "sweep_steps",
    "chunk_order",
    "STEP_BANDS",
    "DEFAULT_F_HZ",
    "DEFAULT_WAVELENGTH_L",
]

#: the default grid: 50 tail-beat frequencies (Hz) ...
DEFAULT_F_HZ = np.linspace(0.0, 2.8, 50)
#: ... × 50 wavelengths (body lengths): the paper's 1.2–2.2 L widened to hold the default
#: wave's 0.95 L (:data:`symfish.waves.DEFAULT_WAVE`)
DEFAULT_WAVELENGTH_L = np.linspace(0.8, 2.2, 50)


def _check_spec(spec: SweepSpec) -> None:
    if not (spec.duration_s > 0 and spec.max_duration_s >= spec.duration_s):
        raise SimulationError(
            "the longest sweep swim must not be shorter than the shortest",
            [BadValue("max_duration_s", spec.max_duration_s, f"≥ duration_s ({spec.duration_s:g} s)")],
        )
    if spec.method not in ("auto", "rk4"):
        raise SimulationError("unknown sweep step method", [BadValue("method", spec.method, "'auto' or 'rk4'")])


def sweep_params(spec: SweepSpec, f_hz: np.ndarray, wavelength_L: np.ndarray) -> np.ndarray:
    """Wave parameter vectors (nλ·nf × n_wave), λ-major, for the scaled family: the
    family's frequency and wave-number roles set from the grid."""
    fish = build_fish(spec.model, spec.family, mode="torque")
    ref = wave_params(fish.model, SwimWave(spec.family, 1.0, 1.0, spec.tail_amplitude_L, dict(spec.params)))

    fam = get_family(fish.family)  # the scaled family: ``ref``'s layout
    i_f, i_k = fam.role_index(FREQUENCY), fam.role_index(WAVE_NUMBER)
    L = fish.model.body_length_m
    rows = []
    for lam in wavelength_L:
        for f in f_hz:
            row = ref.copy()
            if i_f is not None:
                row[i_f] = f
            if i_k is not None:
                row[i_k] = 2 * math.pi / (lam * L)
            rows.append(row)
    return np.array(rows)


#: the grid is cut into bands of frequency × wavelength (contiguous, about equal in count), each
#: with a step of its own: the step :func:`~symfish.swim.step_choice.choose_step` picks at the band's
#: most demanding corner, its highest beat and shortest wave (the ROS34PW2 pilot's step shrinks
#: as the beat rises and the wave shortens: ``fish_4link`` 10 → 19 steps per 0.1 s sample from
#: 0.06 to 2.8 Hz at λ = 0.8 L and 14 at 2.8 Hz, 1.15 L; the 4-joint test fish 10 → 26 at 0.8 L,
#: ≤ 12 from 1.15 L and 10 from 1.5 L)
STEP_BANDS = (4, 3)
_STEPS: Memo[tuple[StepChoice, ...]] = Memo("sweep steps", 16)  #: per spec and grid


def _choose_at(spec: SweepSpec, rows: list[np.ndarray]) -> list[StepChoice]:
    system = build_fish(spec.model, spec.family, mode="torque").system
    sample_count(spec.duration_s, spec.output_dt_s)
    rosw = spec.method != "rk4"
    return [choose_step(system, system.params(w), spec.dt_s, spec.output_dt_s, rosw=rosw) for w in rows]


def sweep_step(spec: SweepSpec, W: np.ndarray) -> StepChoice:
    """The step of the whole grid: the smallest chosen at the rows of lowest and highest f."""
    i = build_fish(spec.model, spec.family, mode="torque").system.frequency_index
    rows = [W[int(np.argmin(W[:, i]))], W[int(np.argmax(W[:, i]))]] if i is not None else [W[0]]
    return cautious_step(_choose_at(spec, rows))


def _bands(values: np.ndarray, n: int) -> tuple[list[np.ndarray], np.ndarray]:
    """The distinct ``values`` in ``n`` contiguous bands (about equal), and each value's band."""
    distinct = np.unique(values)
    bands = np.array_split(distinct, min(n, len(distinct)))
    index = np.concatenate([np.full(len(b), k) for k, b in enumerate(bands)])
    return bands, index[np.searchsorted(distinct, values)]


def _pilot(task: tuple) -> StepChoice:
    """``choose_step`` at one row (``task = (spec, row)``), in a worker."""
    spec, row = task
    return _choose_at(spec, [row])[0]


def _lanes(task: tuple) -> LaneRollout | None:
    """The lane kernel of one step (``task = (spec, method, dt_s)``), built in a worker."""
    spec, method, dt_s = task
    system = build_fish(spec.model, spec.family, mode="torque").system
    return build_lane_swim(system, round_s(spec), dt_s, spec.output_dt_s, method)


def _build_kernels(system, spec: SweepSpec, choices: list[StepChoice], ex: Executor) -> None:  # noqa: ANN001
    """Build the chunks' kernels before the sweep, in this process (forked workers reuse them):
    those not built yet on the local executor's processes when there are several (each worker
    generates and compiles some; this process loads the libraries)."""
    steps = sorted({(c.method, c.dt_s) for c in choices if c.method != "cvodes"})
    swims = [(round_s(spec), dt, spec.output_dt_s, m) for m, dt in steps]
    todo = lane_swim_missing(system, swims)
    if isinstance(ex, LocalExecutor) and ex.workers > 1 and len(todo) > 1:
        lane_swims_built(system, todo, ex.map(_lanes, [(spec, m, dt) for _, dt, _, m in todo]))
    for m, dt in steps:
        chunk_swim(system, spec, StepChoice(m, dt, 0, math.nan))


def sweep_steps(spec: SweepSpec, W: np.ndarray, executor: Executor | None = None) -> list[StepChoice]:
    """The step of each row of ``W``: that of its band of frequency × wavelength
    (:data:`STEP_BANDS`), chosen at the band's highest frequency and shortest wave (largest wave
    number); the band of lowest frequency and shortest waves also at the grid's lowest frequency,
    as :func:`sweep_step`. The highest beats' bands are piloted first; a band below one of them
    of the same or longer waves, where that one takes the bound's own step with ROS34PW2, takes
    it too without a pilot (the bands' corners already stand for their cells on that ordering).
    One step for every row where the family has no frequency. Each round of pilots runs on
    ``executor``'s processes when it is a :class:`~symfish.infra.executor.LocalExecutor` (else
    here); the answer is kept per spec and grid for this process."""
    key = (spec, W.shape, W.tobytes(), STEP_BANDS)
    return list(_STEPS.get(key, lambda: _sweep_steps(spec, W, executor)))


def _sweep_steps(spec: SweepSpec, W: np.ndarray, executor: Executor | None) -> tuple[StepChoice, ...]:
    fish = build_fish(spec.model, spec.family, mode="torque")
    i_f, i_k = fish.system.frequency_index, get_family(fish.family).role_index(WAVE_NUMBER)
    if i_f is None:
        return (sweep_step(spec, W),) * len(W)
    f_bands, f_of = _bands(W[:, i_f], STEP_BANDS[0])
    if i_k is None:
        k_bands, k_of = [np.array([np.nan])], np.zeros(len(W), int)
    else:
        k_bands, k_of = _bands(-W[:, i_k], STEP_BANDS[1])  # by -k: the first band the shortest waves
    nk, k0 = len(k_bands), max(1, math.ceil(spec.output_dt_s / spec.dt_s - 1e-9))

    def corner(a: int, b: int) -> np.ndarray:
        row = W[int(np.flatnonzero(W[:, i_f] == f_bands[a][-1])[0])].copy()
        if i_k is not None:
            row[i_k] = -k_bands[b][0]
        return row

    def pilots(rows: list[np.ndarray]) -> list[StepChoice]:
        if isinstance(executor, LocalExecutor) and executor.workers > 1 and len(rows) > 1:
            return executor.map(_pilot, [(spec, row) for row in rows])
        return _choose_at(spec, rows)

    top, lowest = len(f_bands) - 1, W[int(np.argmin(W[:, i_f]))]
    picked: dict[tuple[int, int], StepChoice] = {}
    # two rounds of pilots: the highest beats' bands (and the grid's lowest beat), then the rest but
    # those under a band of the first round that takes the bound's own step with ROS34PW2
    first = [(top, b) for b in range(nk)]
    got = pilots([corner(a, b) for a, b in first] + [lowest])
    picked.update(zip(first, got[:-1], strict=True))
    at_bound = [(b, c) for (_, b), c in picked.items() if c.method == "rosw" and c.per_sample == k0]
    rest = []
    for a in range(top):
        for b in range(nk):
            implied = [c for b2, c in at_bound if b2 <= b]
            if implied:  # a more demanding band takes the bound's own step: so does this one
                picked[a, b] = implied[0]
            else:
                rest.append((a, b))
    picked.update(zip(rest, pilots([corner(a, b) for a, b in rest]), strict=True))
    picked[0, 0] = cautious_step([got[-1], picked[0, 0]])
    return tuple(picked[a, b] for a, b in zip(f_of, k_of, strict=True))


def chunk_order(choices: Sequence[StepChoice]) -> np.ndarray:
    """The order the cells are chunked in: by step (smallest first, the costliest chunks
    started first so that the pool's last chunks are short), frequency-major within a step
    (a stable sort of the grid's order). A chunk then mostly holds cells of one step: one lane
    kernel call per round, its lanes padded once (cells of several steps in a chunk swim as one
    call per step, each padded to a multiple of :data:`~symfish.compile.lanes.LANES`). The
    cells' numbers do not depend on their chunk (each lane swims alone)."""
    rank = {m: i for i, m in enumerate(("cvodes", "rk4", "rosw"))}
    return np.array(sorted(range(len(choices)), key=lambda i: (choices[i].dt_s, rank[choices[i].method])), dtype=int)


def grid_metrics(
    f_hz: np.ndarray, wavelength_m: np.ndarray, speed: np.ndarray, excursion: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Strouhal number and Lighthill efficiency ([λ, f] arrays); 0 where the fish does not swim."""
    st, eta = np.zeros_like(speed), np.zeros_like(speed)
    for i, lam in enumerate(wavelength_m):
        for j, f in enumerate(f_hz):
            if f > 0 and speed[i, j] > 1e-6:
                st[i, j] = M.strouhal(f, excursion[i, j], speed[i, j])
                eta[i, j] = M.lighthill_efficiency(speed[i, j], f, lam)
    return st, eta


def run_sweep(
    f_hz: Sequence[float] | None = None,
    wavelength_L: Sequence[float] | None = None,
    out_dir: str | Path | None = None,
    *,
    spec: SweepSpec | None = None,
    executor: Executor | None = None,
    scheduler: str | None = None,
    progress: bool = False,
    formats: Sequence[str] = ("csv",),
    command: str | None = None,
) -> ORESweep:
    """Forward speed, power, St, efficiency over the grid (defaults: :data:`DEFAULT_F_HZ` ×
    :data:`DEFAULT_WAVELENGTH_L`, which holds the default wave's 0.95 L), each cell judged
    by the steady rule (:mod:`symfish.studies.ore_cells`; ``sweep.status``), the servo
    saturation of its measured beats, and a diverged cell's reason (``sweep.failures``).

    ``scheduler`` (``tcp://host:port``) runs the chunks on Dask; otherwise
    ``executor`` or a local process pool. Writes ``ore.csv`` and/or ``ore.nc``
    (``formats``), ``ore_map.png`` and ``ore_lines.png`` into ``out_dir`` when
    given, as one set (:mod:`symfish.infra.fileset`); ``sweep.files`` lists them.
    ``command`` is recorded in the NetCDF file (default: this process's).
    """
    spec = spec or SweepSpec()
    _check_spec(spec)
    if out_dir is not None:
        remove_stale(out_dir, "ore")  # left by a killed sweep: gone before this one starts
    f = DEFAULT_F_HZ if f_hz is None else np.asarray(f_hz, dtype=float)
    lam = DEFAULT_WAVELENGTH_L if wavelength_L is None else np.asarray(wavelength_L, float)
    # frequency-major (then by step, chunk_order): a chunk's cells of one beat settle alike (ore_cells)
    order = np.arange(len(lam) * len(f)).reshape(len(lam), len(f)).T.ravel()
    W = sweep_params(spec, f, lam)[order]
    fish = build_fish(spec.model, spec.family, mode="torque")
    ex = executor or get_executor(scheduler)
    try:
        choices = sweep_steps(spec, W, ex)
        _build_kernels(fish.system, spec, choices, ex)
        by_step = chunk_order(choices)
        order, W, choices = order[by_step], W[by_step], [choices[i] for i in by_step]
        tasks = [(spec, W[i : i + spec.chunk], choices[i : i + spec.chunk]) for i in range(0, len(W), spec.chunk)]
        t0 = time.perf_counter()
        with Progress(disable=not progress, transient=True) as bar:
            task = bar.add_task(f"ORE sweep: {len(W)} swims on {ex!r}", total=len(W))
            parts, reasons = [], []
            for part, why in ex.imap(sweep_chunk, tasks):
                parts.append(part)
                reasons += why
                bar.advance(task, len(part))
    finally:
        if executor is None and hasattr(ex, "close"):
            ex.close()  # a client opened here is closed here
    wall = time.perf_counter() - t0
    flat = np.empty((len(W), parts[0].shape[1]))
    flat[order] = np.concatenate(parts)
    grid = flat.reshape(len(lam), len(f), -1)
    dt_grid = np.empty(len(W))
    dt_grid[order] = [c.dt_s for c in choices]
    dt_grid = dt_grid.reshape(len(lam), len(f))  # each cell's step (s), [λ, f]
    speed, power, excursion = grid[..., 0], grid[..., 1], grid[..., 2]
    status = grid[..., 3].astype(np.int8)
    st, eta = grid_metrics(f, lam * fish.model.body_length_m, speed, excursion)
    failures = tuple(
        f"f = {f[k % len(f)]:.4g} Hz, λ = {lam[k // len(f)]:.4g} L: {why}"
        for k, why in sorted(zip(order, reasons, strict=True))  # in grid order, whatever the chunking
        if why is not None
    )
    sweep = ORESweep(
        f,
        lam,
        speed,
        spec,
        {
            "wall_s": wall,
            "executor": repr(ex),
            "swims": len(W),
            "method": cautious_step(choices).method,
            "dt_s": cautious_step(choices).dt_s,
            "dt_s_grid": dt_grid,
        },
        power=power,
        strouhal=st,
        efficiency=eta,
        status=status,
        saturated=grid[..., 4] > 0,
        swim_s=grid[..., 5],
        failures=failures,
    )
    if out_dir is not None:
        files = write_sweep(sweep, Path(out_dir), formats, model=fish.model, command=command)
        sweep = replace(sweep, files=tuple(files))
    return sweep
