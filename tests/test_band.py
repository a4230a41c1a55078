"""A calibrated model's fitted band: kept by default in optimize, p2p and sweep, widened only explicitly."""

from __future__ import annotations

from pathlib import Path

import pytest

from symfish.infra.errors import ScenarioError
from symfish.model import load_model
from symfish.model.band import clip_range, fitted_band, keep_in_band
from symfish.optimize.scenario import load_scenario

OCP = Path(__file__).resolve().parents[1] / "ocp"
CALIBRATED = load_model(OCP / "models" / "srl_tendon_fish-calibrated.toml")
BAND = fitted_band(CALIBRATED)


class Printed:
    """A console stand-in that keeps what is printed."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def print(self, text: str, **_: object) -> None:
        self.lines.append(text)


def test_the_bundled_calibration_records_its_recordings_band():
    # identify: the measured tail-beat frequencies of f1_00 and f1_75 (≈ 0.75 × the labels)
    assert BAND.recordings == ("markers_f1_00.csv", "markers_f1_75.csv")
    assert BAND.tail_beat_hz == pytest.approx((0.747, 1.311), abs=1e-3)
    assert 0.09 < BAND.tail_amplitude_m[0] < BAND.tail_amplitude_m[1] < 0.12
    assert fitted_band(load_model("srl_tendon_fish")) is None


def test_keep_clips_to_the_band_and_widen_warns():
    f, amp, note, warning = keep_in_band(CALIBRATED, (0.5, 2.25), (0.05, 0.05))
    assert f == BAND.tail_beat_hz and amp == (BAND.tail_amplitude_m[0],) * 2
    assert "kept inside" in note and warning == ""
    f, amp, note, warning = keep_in_band(CALIBRATED, (0.5, 2.25), None, widen=True)
    assert f == (0.5, 2.25) and amp is None and "widened" in note and "2.25" in warning
    assert keep_in_band(CALIBRATED, (0.9, 1.0), None, widen=True)[3] == ""  # inside: no warning
    assert keep_in_band(load_model("srl_tendon_fish"), (0.5, 2.25)) == ((0.5, 2.25), None, "", "")
    assert clip_range(2.0, 2.0, (0.7, 1.3)) == (1.3, 1.3) and clip_range(0.1, 0.2, (0.7, 1.3)) == (0.7, 0.7)


def _scenario(tmp_path: Path, name: str, edit: tuple[str, str]) -> Path:
    text = (OCP / "srl_cruise_calibrated.toml").read_text(encoding="utf-8").replace(*edit)
    text = text.replace('model = "models/', f'model = "{OCP.as_posix()}/models/')
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_calibrated_cruise_keeps_f_in_the_band_unless_widened(tmp_path):
    sc = load_scenario(OCP / "srl_cruise_calibrated.toml")
    f = sc.variable("f")
    assert (f.lower, f.upper) == BAND.tail_beat_hz and f.lower <= f.initial <= f.upper
    assert "kept inside" in sc.band_note and sc.band_warning == ""
    widen = ("margin = 0.08", 'margin = 0.08\ncalibrated_band = "widen"')
    wide = load_scenario(_scenario(tmp_path, "wide.toml", widen))
    fixed = _scenario(
        tmp_path, "fixed.toml", ("f = { lower = 0.5, upper = 2.25, initial = 1.0, scale = 2.25 }", "f = 2.0")
    )
    with pytest.raises(ScenarioError, match="variables.f"):
        load_scenario(fixed)
    assert (wide.variable("f").lower, wide.variable("f").upper) == (0.5, 2.25)
    assert "widened" in wide.band_note and "outside" in wide.band_warning


def test_p2p_and_sweep_say_what_they_keep():
    from symfish.cli.p2p import _in_band as p2p_band
    from symfish.cli.sweep import _in_band as sweep_band
    from symfish.studies import SweepSpec

    out = Printed()
    model = str(OCP / "models" / "srl_tendon_fish-calibrated.toml")
    f, amp = p2p_band(out, model, 1.93, 0.1, widen=False)
    assert f == BAND.tail_beat_hz[1] and amp * CALIBRATED.body_length_m == pytest.approx(BAND.tail_amplitude_m[0])
    assert len(out.lines) == 1 and "kept inside" in out.lines[0]
    out = Printed()
    assert p2p_band(out, model, 1.93, None, widen=True) == (1.93, None)
    assert any("warning" in line for line in out.lines)
    out = Printed()
    (f0, f1), spec = sweep_band(out, SweepSpec(model=model), (0.0, 2.8), widen=False)
    assert (f0, f1) == BAND.tail_beat_hz and spec.tail_amplitude_L is None and len(out.lines) == 1
    out = Printed()
    assert sweep_band(out, SweepSpec(), (0.0, 2.8), widen=False)[0] == (0.0, 2.8) and out.lines == []


def test_the_ore_map_outlines_the_calibrated_band():
    from symfish.infra.plots import plt
    from symfish.studies.ore_plots import _mark_band

    fig, ax = plt.subplots()
    _mark_band(ax, CALIBRATED)
    _mark_band(ax, load_model("srl_tendon_fish"))  # uncalibrated: nothing
    assert len(ax.patches) == 1
    x0, x1 = ax.patches[0].get_x(), ax.patches[0].get_x() + ax.patches[0].get_width()
    assert (x0, x1) == pytest.approx(BAND.tail_beat_hz) and "calibrated band" in ax.patches[0].get_label()
    plt.close(fig)
