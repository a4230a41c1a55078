"""The steady-swimming rule (symfish.swim.steady) and `swim` running until steady."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from symfish.cli import main
from symfish.model import load_model
from symfish.studies import run_swim
from symfish.swim.steady import ATTITUDE_TOL_RAD, SPEED_TOL, steady_state, window_beats
from symfish.waves import wave_for

TAPER5 = str(Path(__file__).parents[1] / "data" / "user-fish" / "taper5.toml")


def _path(t: np.ndarray, speed: np.ndarray, f: float) -> np.ndarray:
    """A COM path at ``speed`` (m/s) with a surge and sway at the beat (m)."""
    x = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    x = x + 1e-3 * np.sin(4 * np.pi * f * t)
    return np.c_[x, 5e-3 * np.sin(2 * np.pi * f * t)]


def test_constant_speed_is_steady_and_measured_over_whole_beats():
    f = 1.1
    t = np.arange(0.0, 12.0 + 1e-9, 0.01)
    s = steady_state(t, _path(t, np.full_like(t, 0.2), f), f)
    n = window_beats(f)
    assert s.steady is True and s.beats == n
    assert s.t_to_s == pytest.approx(12.0) and s.t_from_s == pytest.approx(12.0 - n / f)
    assert s.speed_m_s == pytest.approx(0.2, rel=1e-5)  # whole beats: the surge averages out


@pytest.mark.parametrize("tau, steady", [(1.0, True), (8.0, False)])
def test_an_accelerating_swim_is_not_steady(tau, steady):
    f = 1.0
    t = np.arange(0.0, 15.0 + 1e-9, 0.01)
    s = steady_state(t, _path(t, 0.2 * (1 - np.exp(-t / tau)), f), f)
    assert s.steady is steady
    assert (s.change <= SPEED_TOL) is steady


def test_too_short_and_no_beat():
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    com = _path(t, np.full_like(t, 0.1), 1.0)
    short = steady_state(t, com, 1.0)
    assert short.steady is False and not short.measured and "shorter" in short.reason
    still = steady_state(t, com, 0.0)
    assert still.steady is None and "f = 0" in still.reason


def test_attitude_drift_is_not_steady():
    f = 1.0
    t = np.arange(0.0, 12.0 + 1e-9, 0.01)
    com = np.c_[_path(t, np.full_like(t, 0.1), f), np.zeros_like(t)]
    level = np.zeros((t.size, 2))
    rolling = np.c_[np.zeros_like(t), 4 * ATTITUDE_TOL_RAD * t / 6.0]  # roll drifts 2° per 6 s
    assert steady_state(t, com, f, level).steady is True
    s = steady_state(t, com, f, rolling)
    assert s.steady is False and s.attitude_change_rad > ATTITUDE_TOL_RAD


@pytest.fixture(scope="module")
def taper5_swims():
    """The issue's user fish and wave: from 5 s until steady, and a fixed 40 s swim."""
    model = load_model(TAPER5)
    wave = wave_for(model.body_length_m, None, {"c3": 0.15, "f": 0.8}, None)
    return (
        run_swim(model=model, wave=wave, duration_s=5.0, max_duration_s=60.0),
        run_swim(model=model, wave=wave, duration_s=40.0),
    )


def test_taper5_from_5_s_reports_the_steady_speed(taper5_swims):
    """Issue 21: a 5 s swim of taper5 reported 0.107 m/s as steady; 40 s gives 0.218 m/s."""
    short, long = taper5_swims
    assert long.steady.steady is True
    assert short.steady.steady is True and short.result.t[-1] > 5.0  # it swam on until steady
    assert short.metrics.mean_speed_m_s == pytest.approx(long.metrics.mean_speed_m_s, rel=0.02)
    assert long.metrics.mean_speed_m_s > 0.2


def test_fixed_5_s_swim_says_it_is_not_steady():
    model = load_model(TAPER5)
    wave = wave_for(model.body_length_m, None, {"c3": 0.15, "f": 0.8}, None)
    rep = run_swim(model=model, wave=wave, duration_s=5.0)
    assert rep.steady.steady is False and math.isclose(rep.result.t[-1], 5.0)


def test_cli_says_how_long_and_whether_steady(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["swim", "--duration", "2", "--max-duration", "2", "--dt", "0.002", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "NOT STEADY after 2 s" in text and "not steady" in text
    rows = dict(line.split(",", 1) for line in (out / "swim_metrics.csv").read_text().splitlines())
    assert rows["steady"] == "0" and float(rows["swim_s"]) == pytest.approx(2.0)


def test_cli_refuses_a_bound_below_the_minimum(tmp_path, capsys):
    assert main(["swim", "--duration", "5", "--max-duration", "2", "--out", str(tmp_path)]) == 2
    assert "--max-duration" in capsys.readouterr().err
