"""The closed-loop point-to-point study on two families (the full table runs in the notebook)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from symfish.swim.control import HeadingController
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.p2p import BASELINE, format_table, run_p2p
from symfish.swim.simulate import simulate


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("p2p")
    return run_p2p(["lh-quadratic", "lh-cubic"], out), out


def test_reaches_the_target_and_writes_outputs(study):
    s, out = study
    assert s.straight_m == pytest.approx(0.482765046, abs=1e-9)
    for r in s.rows:
        assert r.arrived and 0 < r.time_s < 20
        assert 0.0 <= r.deviation_percent < 15.0
        assert r.energy_J > 0
    rows = list(csv.DictReader(open(out / "p2p.csv")))
    assert [r["family"] for r in rows] == ["lh-quadratic", "lh-cubic"]
    assert (out / "p2p.png").stat().st_size > 10_000
    assert set(s.paths) == {BASELINE, "lh-quadratic", "lh-cubic"}
    assert "lh-cubic" in format_table(s)


def test_travelling_wave_beats_the_standing_wave(study):
    s, _ = study
    for r in s.rows:
        assert r.pi_time_percent > 0  # reaches the target sooner than the oscillating sine
        assert r.pi_percent is not None


def test_positive_offset_turns_left(model):
    """Sign convention of the heading controller: δ > 0 → ψ increases."""
    ctrl = HeadingController(target_m=(0.0, 5.0), kp=4.0, ki=0.0)  # target due left
    fish = build_fish(model, "lh-quadratic", mode="torque", controller=ctrl)
    r = simulate(fish.system, wave_params(fish.model, SwimWave()), 3.0, dt_s=2e-3)
    assert r.delta[-1] > 0.1 and np.mean(r.heading[-50:]) > 0.3


def test_run_swim_writes_csv_and_metrics(tmp_path):
    from symfish.swim.report import run_swim

    rep = run_swim(tmp_path, duration_s=6.0)
    m = rep.metrics
    assert 0.1 < m.mean_speed_m_s < 0.5 and 0.2 <= m.strouhal <= 0.4
    assert m.deviation_percent < 1.0
    lines = (tmp_path / "swim.csv").read_text().splitlines()
    assert lines[0].startswith("t_s,x_m,y_m,psi_rad,q1_rad,q2_rad")
    assert len(lines) == len(rep.result.t) + 1
    assert (tmp_path / "swim.png").exists() and (tmp_path / "swim_metrics.csv").exists()
