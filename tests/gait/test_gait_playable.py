"""The demo's wave: the user's as given, else the default scaled until the fish's servos can play it."""

from __future__ import annotations

from pathlib import Path

import pytest

from symfish.gait import GaitOptions, checked_gait
from symfish.gait.playable import TARGET_USE, amplitude_params, peak_use, playable_wave
from symfish.model import load_model
from symfish.waves import wave_for
from symfish.waves.options import DEFAULT_WAVE

TAPER5 = Path(__file__).resolve().parents[1] / "data" / "user-fish" / "taper5.toml"
OPTIONS = GaitOptions(rate_hz=200.0)


@pytest.fixture(scope="module")
def taper5():
    return load_model(TAPER5)


def test_the_default_wave_is_too_strong_for_taper5(taper5):
    """The premise: at full amplitude taper5's servos exceed their envelope (1.80 on j3_rear, measured)."""
    cg = checked_gait(taper5, wave_for(taper5.body_length_m), OPTIONS)
    assert not cg.check.passed and peak_use(cg) > 1


def test_taper5_gets_the_default_wave_scaled_until_it_passes(taper5):
    chosen = playable_wave(taper5, OPTIONS)
    assert chosen.checked.check.passed and not chosen.chosen_by_user
    assert 0 < chosen.amplitude_scale < 1
    assert peak_use(chosen.checked) <= 1 and peak_use(chosen.checked) > 0.5 * TARGET_USE
    assert amplitude_params() == ("c1", "c2", "c3")
    for name in amplitude_params():
        assert chosen.wave.params[name] == pytest.approx(DEFAULT_WAVE.params[name] * chosen.amplitude_scale, rel=1e-12)
    assert chosen.wave.params["f"] == DEFAULT_WAVE.params["f"]
    assert "scaled by" in chosen.note()


def test_a_fish_that_plays_the_default_keeps_it():
    model = load_model("paper_fish")
    chosen = playable_wave(model, OPTIONS)
    assert chosen.amplitude_scale == 1.0 and chosen.checked.check.passed
    assert dict(chosen.wave.params) == dict(wave_for(model.body_length_m).params)


def test_the_users_wave_is_used_as_given_even_when_it_fails(taper5):
    chosen = playable_wave(taper5, OPTIONS, params={"c3": 0.346})
    assert chosen.chosen_by_user and chosen.amplitude_scale == 1.0
    assert chosen.wave.params["c3"] == 0.346 and not chosen.checked.check.passed
    other = playable_wave(taper5, OPTIONS, family="lh-cubic", params={"c3": 0.1}, f_hz=0.8, wavelength_L=1.2)
    assert other.wave.params["c3"] == 0.1 and other.wave.params["f"] == 0.8
    assert other.wave.params["k"] == pytest.approx(2 * 3.141592653589793 / (1.2 * taper5.body_length_m))
