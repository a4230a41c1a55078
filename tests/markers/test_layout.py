"""Recordings checked against the model (issue 23 item 3): marker count and spacing, repeated
frames, bad cells quoted, the frame rate printed.

Regression cases (each passed silently before): a recording with 8 markers for the 9-marker
srl_tendon_fish; every frame doubled; a NaN cell reported as ``= ''``.
"""

from __future__ import annotations

import numpy as np
import pytest

import symfish.identify.run as run
from symfish.data import FISHSIM_RECORDINGS, data_path
from symfish.infra.errors import MarkerError, ModelError
from symfish.markers import parse_scale, read_markers
from symfish.markers.layout import check_layout
from symfish.model import bundled_model_path, load_model

SCALE = parse_scale("0,1=0.142")
SRL = load_model("srl_tendon_fish")
SOURCE = data_path("fishsim/markers_f1_00.csv")


def _raw() -> np.ndarray:
    return np.loadtxt(SOURCE, delimiter=",")


def _write(tmp_path, a: np.ndarray, name: str = "m.csv") -> str:
    p = tmp_path / name
    p.write_text("\n".join(",".join(f"{v:.6g}" for v in row) for row in a) + "\n")
    return str(p)


class _Built(Exception):
    """Raised in place of building the replay: the recordings were accepted."""


@pytest.fixture
def no_build(monkeypatch):
    def built(*args, **kwargs):
        raise _Built()

    monkeypatch.setattr(run, "build_replay", built)


def test_every_bundled_recording_fits_the_srl_layout(fishsim):
    for rec in fishsim.values():
        assert check_layout(rec, SRL.markers) <= SRL.markers.tolerance_m
    assert SRL.markers.count == 9 and len(fishsim) == len(FISHSIM_RECORDINGS)


def test_eight_markers_for_a_nine_marker_fish_are_refused_before_any_swim(tmp_path, no_build):
    path = _write(tmp_path, _raw()[:, :16])
    with pytest.raises(MarkerError) as err:
        run.load_cases(SRL, [path], 60.0, SCALE, (0, 1))
    assert "8 markers, the model expects 9" in str(err.value) and "18 columns" in str(err.value)


def test_markers_in_another_order_do_not_fit(tmp_path):
    a = _raw().reshape(-1, 9, 2)
    swapped = a[:, [0, 1, 8, 3, 4, 5, 6, 7, 2]].reshape(len(a), -1)  # fin tip and body end swapped
    rec = read_markers(_write(tmp_path, swapped), 60.0, SCALE)
    with pytest.raises(MarkerError, match="do not sit where the model puts them") as err:
        check_layout(rec, SRL.markers)
    assert "marker 2" in str(err.value) or "marker 8" in str(err.value)


def test_a_recording_that_fits_goes_on_with_its_frame_rate_said(tmp_path, no_build):
    said: list[str] = []
    with pytest.raises(_Built):
        run.load_cases(SRL, [SOURCE], 60.0, SCALE, (0, 1), progress=said.append)
    assert any("frame rate 60 frames/s" in s and "cannot reveal a wrong one" in s for s in said)


def test_every_frame_doubled_is_refused_even_with_repair(tmp_path):
    path = _write(tmp_path, np.repeat(_raw(), 2, axis=0))
    for repair in (False, True):
        with pytest.raises(MarkerError, match="301 of 602 frames repeat the row before") as err:
            read_markers(path, 60.0, SCALE, repair=repair)
        assert "row 2" in str(err.value)


def test_one_repeated_frame_is_refused_or_repaired_with_its_count(tmp_path):
    a = _raw()
    a[100] = a[99]
    path = _write(tmp_path, a)
    with pytest.raises(MarkerError, match="1 of 301 frames repeat the row before") as err:
        read_markers(path, 60.0, SCALE)
    assert "row 101" in str(err.value) and "--repair" in str(err.value)
    rec = read_markers(path, 60.0, SCALE, repair=True)
    assert rec.repairs["duplicates"] == 1
    assert np.allclose(rec.xy[100], (rec.xy[99] + rec.xy[101]) / 2)


@pytest.mark.parametrize("text", ["nan", "inf", "-Infinity", "NaN"])
def test_a_bad_cell_is_reported_with_its_text(tmp_path, text):
    path = tmp_path / "m.csv"
    lines = [",".join(f"{v:.6g}" for v in row) for row in _raw()]
    cells = lines[7].split(",")
    cells[4] = text
    lines[7] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MarkerError) as err:
        read_markers(path, 60.0, SCALE)
    assert f"row 8, column 5 (x2) = {text!r}" in str(err.value)


@pytest.mark.parametrize(
    "value, words",
    [
        ("[0.0, 0.3, 0.2]", "non-decreasing"),
        ("[0.0]", "2 to 64"),
        ("[0.0, 1e300]", "[0, 100] m"),
        ('"front"', "2 to 64"),
    ],
)
def test_a_bad_marker_layout_is_a_model_error(tmp_path, value, words):
    text = bundled_model_path("srl_tendon_fish").read_text(encoding="utf-8")
    old = "positions_m = [0.0, 0.142, 0.357, 0.376, 0.406, 0.438, 0.468, 0.488, 0.551]"
    assert old in text
    path = tmp_path / "m.toml"
    path.write_text(text.replace(old, f"positions_m = {value}"), encoding="utf-8")
    with pytest.raises(ModelError) as err:
        load_model(path)
    assert "markers.positions_m" in str(err.value) and words in str(err.value)
