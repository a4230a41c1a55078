"""The ORE sweep under the steady rule: swims go on only where needed, every cell has a status,
a failed cell keeps the others, the default grid holds the default wave."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import symfish.studies.ore_cells as cells
import symfish.studies.ore_metrics as ore_metrics
from symfish.cli import main
from symfish.infra.executor import LocalExecutor
from symfish.studies.ore import DEFAULT_WAVELENGTH_L, SweepSpec, run_sweep, sweep_params
from symfish.studies.ore_result import FAILED, NO_BEATS, NOT_STEADY, STEADY
from symfish.swim.fish import build_fish
from symfish.swim.settle import simulate_until_steady
from symfish.waves import DEFAULT_WAVE

F = np.array([0.0, 0.8, 2.4])
LAM = np.array([1.2])
SPEC = SweepSpec(duration_s=4.0, max_duration_s=12.0, measure_s=2.0, chunk=5)


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("ore")
    return run_sweep(F, LAM, out, spec=SPEC, executor=LocalExecutor(1), formats=("csv", "nc")), out


def test_status_per_cell_and_swims_extended_only_where_needed(swept):
    sweep, out = swept
    assert sweep.status.tolist() == [[NO_BEATS, NOT_STEADY, STEADY]]
    assert sweep.swim_s[0, 0] == pytest.approx(4.0)  # f = 0: the rule does not apply, no extension
    assert sweep.swim_s[0, 1] == pytest.approx(12.0)  # 0.8 Hz: not steady by the bound
    assert 4.0 < sweep.swim_s[0, 2] <= 12.0 + 1e-9
    assert sweep.peak()[0] == 2.4  # the fastest steady cell
    with xr.open_dataset(out / "ore.nc", engine="scipy") as ds:
        assert ds["status"].dtype == np.int8 and ds["status"].values.ravel().tolist() == [-1, 0, 1]
        assert "not steady" in ds["status"].attrs["long_name"]
        for name in ds.data_vars:
            assert np.isfinite(ds[name].values).all(), name


def test_a_steady_cell_agrees_with_a_swim_by_the_same_rule(swept):
    """The cell's speed against a 1 ms-bounded swim sampled every 10 ms, steady by the rule."""
    sweep = swept[0]
    fish = build_fish(SPEC.model, SPEC.family, mode="torque")
    w = sweep_params(SPEC, np.array([2.4]), LAM)[0]
    r, v = simulate_until_steady(fish.system, w, 2.4, 10.0, 40.0)
    assert v.steady is True
    assert sweep.speed[0, 2] == pytest.approx(v.speed_m_s, rel=0.02)


def test_the_default_grid_holds_the_default_wave():
    assert DEFAULT_WAVELENGTH_L.min() <= DEFAULT_WAVE.wavelength_L <= DEFAULT_WAVELENGTH_L.max()
    from symfish.cli import build_parser

    args = build_parser().parse_args(["sweep"])
    lo, hi = args.wavelength_range
    assert lo <= DEFAULT_WAVE.wavelength_L <= hi


def _fail_second_cell(monkeypatch):
    """The chunk's second cell (its middle frequency) diverges at t = 3.2 s: its kernel lane's
    samples from then on are non-finite (the path a real divergence takes)."""
    real = cells.LaneRollout.__call__

    def diverge(self, x0, p):  # noqa: ANN001, ANN202
        y, x_end = real(self, x0, p)
        if p.shape[1] == 3:  # the round that holds every cell
            y[1, y[1, :, 0] >= 3.2 - 1e-9, 1] = np.nan
        return y, x_end

    monkeypatch.setattr(cells.LaneRollout, "__call__", diverge)


def test_a_failed_cell_keeps_the_others(monkeypatch):
    _fail_second_cell(monkeypatch)
    spec = SweepSpec(duration_s=4.0, max_duration_s=4.0, measure_s=2.0, chunk=5)
    sweep = run_sweep(np.array([1.0, 1.6, 2.4]), LAM, spec=spec, executor=LocalExecutor(1))
    assert sweep.status[0, 1] == FAILED and sweep.speed[0, 1] == 0.0
    assert (sweep.status[0, [0, 2]] != FAILED).all() and (sweep.speed[0, [0, 2]] > 0.05).all()
    assert len(sweep.failures) == 1 and "f = 1.6 Hz" in sweep.failures[0]
    assert "t = 3.2 s" in sweep.failures[0]


def test_cli_exit_1_when_a_cell_failed(monkeypatch, tmp_path, capsys):
    _fail_second_cell(monkeypatch)
    args = [
        "sweep",
        "--grid",
        "3x1",
        "--f-range",
        "1:2.4",
        "--wavelength-range",
        "1.2:1.2",
        "--duration",
        "4",
        "--max-duration",
        "4",
        "--measure",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
    ]
    assert main(args) == 1
    text = capsys.readouterr().out
    assert "1 failed" in text and "failed cell: f = 1.7 Hz" in text
    assert len((tmp_path / "ore.csv").read_text().splitlines()) == 4  # every cell kept


def test_drive_saturation_is_full_drive_on_the_dc_line():
    from symfish.model import load_model
    from symfish.swim.servo import ServoModel
    from symfish.swim.simulate import SwimResult

    servo = ServoModel.from_model(load_model("paper_fish"))
    n, nj = 5, len(servo.stall_torque_N_m)
    ts, w = np.asarray(servo.stall_torque_N_m), np.asarray(servo.no_load_speed_rad_s)
    dq = np.zeros((n, 3 + nj))
    dq[:, 3:] = 0.5 * w  # joints at half the no-load speed
    z = np.zeros(n)

    def result(tau):
        return SwimResult(
            np.arange(n) * 0.1,
            np.zeros((n, 3 + nj)),
            dq,
            tau,
            np.zeros((n, 3 + nj)),
            z,
            z,
            np.zeros((n, 2)),
            np.zeros((n, 2)),
            z,
        )

    sel = np.ones(n, bool)
    assert ore_metrics.drive_saturated(result(np.tile(0.5 * ts, (n, 1))), sel, servo)  # u = 1: full drive
    assert not ore_metrics.drive_saturated(result(np.tile(0.4 * ts, (n, 1))), sel, servo)


def test_each_band_of_the_grid_swims_at_its_own_step():
    """fish_4link, 2 beats × 2 wavelengths (four bands of one cell each): each row at the step
    chosen at its own cell, shorter at the higher beat and the shorter wave; the sweep step is the
    smallest of them; the pilots run on the executor's processes."""
    from symfish.studies import ore
    from symfish.swim.step_choice import choose_step

    spec = SweepSpec(model="fish_4link")
    W = ore.sweep_params(spec, np.array([1.6, 2.8]), np.array([0.8, 1.5]))[[0, 2, 1, 3]]  # frequency-major
    steps = ore.sweep_steps(spec, W, LocalExecutor(2))  # the pilots on two processes
    system = build_fish(spec.model, spec.family, mode="torque").system
    assert steps == [choose_step(system, system.params(w), spec.dt_s, spec.output_dt_s) for w in W]
    assert steps[0].dt_s > steps[2].dt_s and steps[1].dt_s > steps[0].dt_s  # λ 0.8 L, 1.5 L at 1.6 Hz; 2.8 Hz
    assert min(c.dt_s for c in steps) == ore.sweep_step(spec, W).dt_s


def test_bands_under_one_at_the_bound_take_its_step_without_a_pilot(monkeypatch):
    """Paper fish: its highest beat takes the bound's own step with ROS34PW2 at every wavelength,
    so the lower bands are not piloted, and their steps are those their own pilots choose."""
    from symfish.studies import ore

    spec = SweepSpec(dt_s=0.0105)  # a bound of its own (still 10 steps a sample): no pilot cached elsewhere
    W = ore.sweep_params(spec, np.array([1.0, 2.8]), np.array([0.8, 1.5, 2.2]))[[0, 2, 4, 1, 3, 5]]
    system = build_fish(spec.model, spec.family, mode="torque").system
    real, beats = ore.choose_step, []

    def counted(system, p, *a, **k):  # noqa: ANN001, ANN202
        beats.append(float(p[system.frequency_index]))
        return real(system, p, *a, **k)

    monkeypatch.setattr(ore, "choose_step", counted)
    steps = ore.sweep_steps(spec, W)
    assert len(beats) == 4  # the 2.8 Hz band's three wavelengths and the grid's lowest beat
    want = [real(system, system.params(w), spec.dt_s, spec.output_dt_s) for w in W]
    assert [(c.method, c.dt_s) for c in steps] == [(c.method, c.dt_s) for c in want]
    assert {(c.method, c.per_sample) for c in steps} == {("rosw", 10)}


def test_the_cli_prints_the_cells_range_of_steps():
    from symfish.cli.sweep import _steps

    assert _steps({"dt_s": 0.1 / 19, "dt_s_grid": np.array([[0.01, 0.1 / 19], [0.1 / 11, 0.01]])}) == "steps 5.26–10 ms"
    assert _steps({"dt_s": 0.01, "dt_s_grid": np.full((2, 3), 0.01)}) == "step 10 ms"
