"""The ORE chunk judged on arrays (all its cells at once) gives the same bits as one cell at a
time: the interpolation, the steady verdicts, the divergence check and a whole chunk's columns."""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import symfish.studies.ore_cells as cells
import symfish.studies.ore_metrics as ore_metrics
from symfish.infra.errors import SimulationError
from symfish.studies.ore import SweepSpec, sweep_params, sweep_step
from symfish.swim.fish import build_fish
from symfish.swim.samples import check_samples, failing, result_from_outputs, result_from_samples
from symfish.swim.servo import ServoModel
from symfish.swim.settle import swim_steady
from symfish.swim.steady import Steady, interp_at, steady_state, steady_states
from symfish.swim.step_choice import StepChoice


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(2, 40),
    seed=st.integers(0, 2**31 - 1),
    where=st.floats(-0.5, 1.5),
    on_sample=st.booleans(),
)
def test_interp_is_numpys_to_the_bit(n, seed, where, on_sample):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 1.0, n))
    v = rng.normal(size=(3, n, 2)) * 10.0 ** rng.integers(-6, 6)
    x = float(t[int(abs(where) * (n - 1)) % n]) if on_sample else float(t[0] + where * (t[-1] - t[0]))
    got = interp_at(t, v, x)
    want = np.array([[np.interp(x, t, v[s, :, k]) for k in range(2)] for s in range(3)])
    assert np.array_equal(got, want)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), f=st.sampled_from([0.0, 0.3, 0.8, 1.37, 2.8]), dur=st.floats(1.0, 12.0))
def test_steady_states_equal_steady_state_per_swim(seed, f, dur):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, dur + 1e-9, 0.1)
    drift = rng.uniform(0.0, 0.2, (4, 1, 2)) * t[None, :, None] * (1 - np.exp(-t[None, :, None] / rng.uniform(0.5, 5)))
    com = drift + 1e-3 * rng.normal(size=(4, len(t), 2))
    assert steady_states(t, com, f) == [steady_state(t, c, f) for c in com]


def test_failing_flags_exactly_the_swims_check_samples_refuses():
    system = build_fish("paper_fish", mode="torque").system
    s = system.output_slices
    rng = np.random.default_rng(3)
    Y = rng.normal(scale=0.1, size=(4, 20, system.output_slices["delta"].stop + 1))
    Y[1, 7, s["com"].start] = np.nan
    Y[2, 11, s["dq"].start] = 60.0  # base speed above the 50 m/s limit
    flags = failing(system, Y)
    for y, flag in zip(Y, flags, strict=True):
        if flag:
            with pytest.raises(SimulationError):
                check_samples(system, y, 50.0)
        else:
            check_samples(system, y, 50.0)
    assert flags.tolist() == [False, True, True, False]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), measured=st.booleans(), frac=st.floats(0.05, 0.9), still=st.integers(0, 2))
def test_the_swims_measured_at_once_equal_each_measured_alone(seed, measured, frac, still):
    """swims_metrics (a chunk's retiring swims on their arrays) gives cell_metrics' bits for each
    swim: speed, power, tail excursion (swims that did not move included), saturation."""
    fish = build_fish("paper_fish", mode="torque")
    system, servo, s = fish.system, ServoModel.from_model(fish.model), fish.system.output_slices
    rng = np.random.default_rng(seed)
    n, N = 5, 60
    S = rng.normal(size=(n, N, s["delta"].stop + 1))
    S[:, :, 0] = np.arange(N) * 0.1
    S[:, :, s["com"]] = np.cumsum(rng.normal(0.01, 0.01, (n, N, 2)), axis=1)
    S[:still, :, s["com"]] = S[:still, :1, s["com"]]  # swims that did not move: no excursion
    S[:, :, s["tau"]] *= np.array([0.01, 10.0, 0.01, 10.0, 0.01])[:, None, None]  # two drives saturate
    S[:, :, s["dq"]] *= 0.1  # joint rates far inside the no-load speed (u's σ ≈ 0.02): the torques decide
    S[:, :, -1] = np.cumsum(rng.uniform(0, 0.1, (n, N)), axis=1)
    t0 = float(S[0, -1, 0]) * frac
    if measured:
        vs = [Steady(True, "", t0, float(S[0, -1, 0]), 2, float(u)) for u in rng.uniform(0, 0.3, n)]
    else:
        vs = [Steady(None, "no beats")] * n
    with mock.patch.object(ore_metrics, "result_from_samples", side_effect=AssertionError("one at a time")):
        got = ore_metrics.swims_metrics(system, S, vs, 2.0, servo)  # on the arrays: no SwimResult per swim
    want = [
        ore_metrics.cell_metrics(result_from_samples(system, y, check=False), v, 2.0, servo)
        for y, v in zip(S, vs, strict=True)
    ]
    assert np.array_equal(got, np.array(want))
    assert got[:, 4].tolist() == [0, 1, 0, 1, 0]  # saturated and unsaturated swims compared
    assert (got[:still, 2] == 0).all() and (got[still:, 2] > 0).all()  # and swims that did not move


def test_measured_and_unmeasured_verdicts_sharing_a_window_start_are_each_measured_as_alone():
    """A measured verdict whose window starts where an unmeasured one's last ``measure_s`` does
    keeps its own speed (not the window's), and no verdicts give no rows."""
    fish = build_fish("paper_fish", mode="torque")
    system, servo, s = fish.system, ServoModel.from_model(fish.model), fish.system.output_slices
    rng = np.random.default_rng(3)
    S = rng.normal(size=(2, 40, s["delta"].stop + 1))
    S[:, :, 0] = np.arange(40) * 0.1
    S[:, :, s["com"]] = np.cumsum(rng.normal(0.01, 0.01, (2, 40, 2)), axis=1)
    S[:, :, -1] = np.cumsum(rng.uniform(0, 0.1, (2, 40)), axis=1)
    t1 = float(S[0, -1, 0])
    vs = [Steady(True, "", t1 - 2.0, t1, 2, 0.123), Steady(None, "no beats")]
    got = ore_metrics.swims_metrics(system, S, vs, 2.0, servo)
    want = [
        ore_metrics.cell_metrics(result_from_samples(system, y, check=False), v, 2.0, servo)
        for y, v in zip(S, vs, strict=True)
    ]
    assert np.array_equal(got, np.array(want))
    assert got[0, 0] == 0.123 and got[1, 0] != 0.123
    assert ore_metrics.swims_metrics(system, S[:0], [], 2.0, servo).shape == (0, len(ore_metrics.COLUMNS))


def _per_cell(spec, system, servo, W, freq, choice):  # noqa: ANN001, ANN202
    """The chunk as it was judged before (one cell at a time, a SwimResult per cell per round)."""
    n, M_ = W.shape[0], spec.chunk
    Wp = np.vstack([W, np.repeat(W[-1:], M_ - n, axis=0)]) if n < M_ else W
    P = np.stack([system.params(w) for w in Wp], axis=1)
    X = np.asarray(system.functions["initial"].map(M_)(np.zeros((system.n_base, M_)), P))
    Y0 = np.asarray(system.functions["output"].map(M_)(X, P))
    fn = cells.chunk_swim(system, spec, choice)  # the chunk's kernel (its own test: test_lanes)
    blocks: list[list[np.ndarray]] = [[] for _ in range(n)]
    out, why = np.zeros((n, len(ore_metrics.COLUMNS))), [None] * n
    pending, work, swum = set(range(n)), np.zeros(M_), 0.0
    while pending:
        Y3, X = fn(X, P)  # cells × samples × (outputs + work)
        N = Y3.shape[1]
        Y = Y3.transpose(2, 0, 1).reshape(Y3.shape[2], -1)  # CasADi's map layout: (outputs + work) × (cells · samples)
        swum = float(np.nanmax(Y[0, N - 1 :: N]))
        for i in sorted(pending):
            y = Y[:, i * N : (i + 1) * N].copy()
            y[-1] += work[i]
            blocks[i].append(y)
            if swum < spec.duration_s - 1e-9:
                continue
            try:
                r = result_from_outputs(system, np.hstack(blocks[i]), Y0[:, i])
            except SimulationError as e:
                out[i], why[i] = cells._failed(e, swum)
                pending.discard(i)
                continue
            v = swim_steady(r, freq[i])
            if v.steady is not False or swum >= spec.max_duration_s - 1e-9:
                out[i] = ore_metrics.cell_metrics(r, v, spec.measure_s, servo)
                pending.discard(i)
        work += Y[-1, N - 1 :: N]
    return out, why


def test_a_chunk_judged_on_arrays_equals_the_per_cell_chunk():
    """Two beats in one chunk (f = 0, 0.8, 2.4 Hz; the 0.8 Hz cells swim on to the bound), the last
    cell padded: every column and reason the same bits."""
    spec = SweepSpec(duration_s=4.0, max_duration_s=12.0, measure_s=2.0, chunk=8)
    W = sweep_params(spec, np.array([0.0, 0.8, 2.4]), np.array([1.0, 1.6]))[[0, 3, 1, 4, 2, 5, 2]]
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, servo = fish.system, ServoModel.from_model(fish.model)
    freq = [float(w[system.frequency_index]) for w in W]
    choice = sweep_step(spec, W)
    new = cells._batched(spec, system, servo, W, freq, [choice] * len(W))
    old = _per_cell(spec, system, servo, W, freq, choice)
    assert np.array_equal(new[0], old[0]) and new[1] == old[1]
    assert sorted(set(new[0][:, 3])) == [-1, 0, 1]  # no beats, not steady and steady cells all present


def test_a_chunk_of_two_steps_equals_its_cells_at_each():
    """Cells of one chunk at two steps (ROS34PW2 at 10 ms, RK4 at 1/11 of the sample): the same
    bits as the chunk of each step alone."""
    spec = SweepSpec(duration_s=4.0, max_duration_s=8.0, measure_s=2.0, chunk=6)
    W = sweep_params(spec, np.array([0.0, 0.8, 2.4]), np.array([1.0, 1.6]))[[0, 3, 1, 4, 2, 5]]
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, servo = fish.system, ServoModel.from_model(fish.model)
    freq = [float(w[system.frequency_index]) for w in W]
    rosw, rk4 = StepChoice("rosw", 0.01, 10, float("nan")), StepChoice("rk4", 0.1 / 11, 11, float("nan"))
    mixed = [rosw, rk4, rk4, rosw, rosw, rk4]
    got = cells._batched(spec, system, servo, W, freq, mixed)
    for c in (rosw, rk4):
        rows = [i for i, m in enumerate(mixed) if m == c]
        alone = cells._batched(spec, system, servo, W[rows], [freq[i] for i in rows], [c] * len(rows))
        assert np.array_equal(got[0][rows], alone[0]) and [got[1][i] for i in rows] == alone[1]


def test_cells_are_chunked_by_step_smallest_first():
    """run_sweep's chunk order: the smallest step's cells first, the grid's (frequency-major)
    order kept within a step, so a chunk holds one step's cells where it can."""
    from symfish.studies import ore

    rosw, rk4 = StepChoice("rosw", 0.01, 10, float("nan")), StepChoice("rk4", 0.1 / 11, 11, float("nan"))
    fine = StepChoice("rosw", 0.005, 20, float("nan"))
    assert ore.chunk_order([rosw, rk4, rosw, fine, rk4, fine]).tolist() == [3, 5, 1, 4, 0, 2]


def test_kernels_of_several_steps_are_built_on_the_workers():
    """Two steps this process has not built yet: built on two processes, then loaded here and
    kept (the chunks' kernels), giving the numbers of their libraries."""
    from symfish.infra.executor import LocalExecutor
    from symfish.studies import ore
    from symfish.swim.integrator import build_lane_swim

    spec = SweepSpec(duration_s=3.0, max_duration_s=3.0)  # 1.5 s rounds: kernels of their own
    system = build_fish(spec.model, spec.family, mode="torque").system
    rosw, rk4 = StepChoice("rosw", 0.01, 10, float("nan")), StepChoice("rk4", 0.1 / 11, 11, float("nan"))
    swims = [(1.5, c.dt_s, spec.output_dt_s, c.method) for c in (rosw, rk4)]
    assert len(ore.lane_swim_missing(system, swims)) == 2
    ore._build_kernels(system, spec, [rosw, rk4, rosw], LocalExecutor(2))
    assert ore.lane_swim_missing(system, swims) == []
    W = sweep_params(spec, np.array([1.4]), np.array([0.9, 1.7]))
    P = np.stack([system.params(w) for w in W], axis=1)
    X = np.asarray(system.functions["initial"].map(2)(np.zeros((system.n_base, 2)), P))
    for c in (rosw, rk4):
        got = cells.chunk_swim(system, spec, c)
        assert got is build_lane_swim(system, 1.5, c.dt_s, spec.output_dt_s, c.method)
        here = cells.LaneRollout.__new__(cells.LaneRollout)
        here._load(str(got.library), got._symbol, got._sizes)
        assert all(np.array_equal(a, b) for a, b in zip(got(X, P), here(X, P), strict=True))


def test_the_scalar_fallback_gives_the_lanes_sweep(monkeypatch):
    """Where the lane kernel cannot be built (``build_lane_swim`` None: not x86, glibc < 2.35, a
    failed build) a sweep runs on CasADi's ``map`` of the scalar swim: the same statuses and swim
    lengths, speed and power to rounding (libmvec's sin/cos/atan2 against libm's)."""
    from symfish.infra.executor import LocalExecutor
    from symfish.studies import ore

    spec = SweepSpec(duration_s=3.0, max_duration_s=9.0, measure_s=1.5, chunk=3)
    f, lam = np.array([0.0, 0.7, 1.6, 2.8]), np.array([0.8, 2.2])
    lanes = ore.run_sweep(f, lam, spec=spec, executor=LocalExecutor(1))
    monkeypatch.setattr(cells, "build_lane_swim", lambda *a, **k: None)
    scalar = ore.run_sweep(f, lam, spec=spec, executor=LocalExecutor(1))
    assert np.array_equal(scalar.status, lanes.status) and np.array_equal(scalar.swim_s, lanes.swim_s)
    assert len(set(lanes.status.ravel().tolist())) >= 2  # more than one verdict compared
    for a, b in ((scalar.speed, lanes.speed), (scalar.power, lanes.power)):
        assert np.allclose(a, b, rtol=1e-12, atol=0.0, equal_nan=True)


def test_a_cell_whose_state_goes_non_finite_fails_alone(monkeypatch):
    """One cell's end state made NaN after the first round (the kernel's real divergence path, not a
    raising stub): that cell is FAILED with a reason and leaves the lanes; every other cell gives
    the clean run's bits. A non-finite initial sample is refused too."""
    spec = SweepSpec(duration_s=4.0, max_duration_s=12.0, measure_s=2.0, chunk=8)
    W = sweep_params(spec, np.array([0.8, 2.4]), np.array([1.0, 1.6, 2.0]))[[0, 2, 4, 1, 3, 5]]
    fish = build_fish(spec.model, spec.family, mode="torque")
    system, servo = fish.system, ServoModel.from_model(fish.model)
    freq = [float(w[system.frequency_index]) for w in W]
    choices = [sweep_step(spec, W)] * len(W)
    clean = cells._batched(spec, system, servo, W, freq, choices)
    target, real, lanes = system.params(W[1]), cells.LaneRollout.__call__, []

    def diverge(self, x0, p):  # noqa: ANN001, ANN202
        y, x_end = real(self, x0, p)
        lanes.append(p.shape[1])
        if len(lanes) == 1:
            x_end[3, [k for k in range(p.shape[1]) if np.array_equal(p[:, k], target)]] = np.nan
        return y, x_end

    monkeypatch.setattr(cells.LaneRollout, "__call__", diverge)
    got = cells._batched(spec, system, servo, W, freq, choices)
    assert got[0][1, 3] == cells.FAILED and "non-finite" in got[1][1]
    others = [0, 2, 3, 4, 5]
    assert np.array_equal(got[0][others], clean[0][others])
    assert [got[1][i] for i in others] == [clean[1][i] for i in others]
    assert lanes[0] == 6 and len(lanes) > 2 and max(lanes[2:]) < 6  # it swims one round more, then leaves
    monkeypatch.setattr(cells.LaneRollout, "__call__", real)
    output = system.functions["output"]  # the initial sample, made outside the kernel

    class FirstSampleNaN:
        def map(self, m):  # noqa: ANN001, ANN201
            def first(X, P):  # noqa: ANN001, ANN202
                Y0 = np.asarray(output.map(m)(X, P))
                Y0[1, 2] = np.nan  # one output of the third cell
                return Y0

            return first

    monkeypatch.setitem(system.functions, "output", FirstSampleNaN())
    got = cells._batched(spec, system, servo, W, freq, choices)
    assert got[0][2, 3] == cells.FAILED and "non-finite" in got[1][2]
    others = [0, 1, 3, 4, 5]
    assert np.array_equal(got[0][others], clean[0][others])
