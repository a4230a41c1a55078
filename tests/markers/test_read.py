"""Marker files: every kind of bad file gives a MarkerError naming file, row and column."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symfish.data import data_path
from symfish.infra.errors import MarkerError, SymfishError
from symfish.markers import parse_pair, parse_scale, read_markers

SCALE = parse_scale("0,1=0.142")


def _good(n: int = 120, m: int = 4) -> np.ndarray:
    """A fish-like file in pixels: markers 40 px apart along x, swimming at 20 px/s, a tail wiggle."""
    t = np.arange(n) / 60
    xy = np.zeros((n, m, 2))
    for k in range(m):
        xy[:, k, 0] = 1000 - 40 * k - 20 * t
        xy[:, k, 1] = 500 + (5 * max(0, k - 1)) * np.sin(2 * np.pi * 1.0 * t)
    return xy.reshape(n, -1)


def _write(tmp_path, rows: list[str]) -> str:
    p = tmp_path / "m.csv"
    p.write_text("\n".join(rows) + "\n")
    return str(p)


def _rows(a: np.ndarray) -> list[str]:
    return [",".join(f"{v:.3f}" for v in r) for r in a]


def test_real_file_scale_is_about_a_millimetre_per_pixel(fishsim):
    for rec in fishsim.values():
        assert 1.0e-3 <= rec.metres_per_unit <= 1.07e-3
        assert rec.repairs == {"missing": 0, "jumps": 0, "duplicates": 0}
        d = np.linalg.norm(rec.xy[:, 0] - rec.xy[:, 1], axis=1)
        assert abs(np.median(d) - 0.142) < 1e-12


def test_good_file_reads(tmp_path):
    rec = read_markers(_write(tmp_path, _rows(_good())), 60, SCALE)
    assert rec.xy.shape == (120, 4, 2)
    assert rec.metres_per_unit == pytest.approx(0.142 / 40)
    assert rec.duration_s == pytest.approx(119 / 60)


def _set(row: int, col: int, value: str):
    def edit(rows: list[str]) -> None:
        cells = rows[row].split(",")
        cells[col] = value
        rows[row] = ",".join(cells)

    return edit


@pytest.mark.parametrize(
    "edit, message, where",
    [
        (lambda r: r.__setitem__(7, r[7] + ",1.0"), "ragged row", "row 8"),
        (_set(5, 3, ""), "empty or NaN", "row 6, column 4 (y1)"),
        (_set(9, 0, "nan"), "empty or NaN", "row 10, column 1 (x0)"),
        (lambda r: r.insert(0, ",".join(f"c{i}" for i in range(8))), "header", "row 1, column 1 (x0)"),
        (_set(3, 2, "abc"), "not a number", "row 4, column 3 (x1)"),
        (_set(40, 6, "5000"), "marker 3 jumps", "row 41, column 7 (x3)"),
        (lambda r: r.__setitem__(20, ""), "ragged row", "row 21"),
    ],
)
def test_bad_file_names_row_and_column(tmp_path, edit, message, where):
    rows = _rows(_good())
    edit(rows)
    path = _write(tmp_path, rows)
    with pytest.raises(MarkerError) as err:
        read_markers(path, 60, SCALE)
    text = str(err.value)
    assert message in text and where in text and path in text


def test_too_few_frames_and_empty_file(tmp_path):
    with pytest.raises(MarkerError, match="too few frames"):
        read_markers(_write(tmp_path, _rows(_good(30))), 60, SCALE)
    (tmp_path / "e.csv").write_text("\n\n")
    with pytest.raises(MarkerError, match="empty file"):
        read_markers(tmp_path / "e.csv", 60, SCALE)
    with pytest.raises(MarkerError, match="cannot read"):
        read_markers(tmp_path / "nope.csv", 60, SCALE)


def test_repair_interpolates_and_counts(tmp_path):
    good = _good()
    bad = good.copy()
    bad[10, 2:4] = np.nan  # marker 1 lost in one frame
    bad[50:53, 6] += 300.0  # marker 3 jumps away for 3 frames and comes back
    rows = _rows(bad)
    _set(30, 0, "")(rows)  # marker 0, empty x
    rec = read_markers(_write(tmp_path, rows), 60, SCALE, repair=True)
    assert rec.repairs == {"missing": 2, "jumps": 3, "duplicates": 0}
    scale = rec.metres_per_unit
    # the repaired cells are the linear interpolation of the true, smooth path: within 0.2 px
    assert np.abs(rec.xy.reshape(len(good), -1) / scale - good).max() < 0.2


def test_repair_refuses_long_gaps(tmp_path):
    bad = _good()
    bad[20:40, 4:6] = np.nan
    with pytest.raises(MarkerError, match="marker 2 lost for 20 frames"):
        read_markers(_write(tmp_path, _rows(bad)), 60, SCALE, repair=True)


def test_parse_arguments():
    assert parse_pair("0,1") == (0, 1)
    assert parse_scale("2,5=0.3").distance_m == 0.3
    for bad in ("0", "1,1", "a,b", "-1,2"):
        with pytest.raises(MarkerError):
            parse_pair(bad)
    for bad in ("0,1", "0,1=x", "0,1=-2", "0,1=nan"):
        with pytest.raises(MarkerError):
            parse_scale(bad)


_REAL = data_path("fishsim/markers_f1_00.csv").read_text().splitlines()


@st.composite
def _mangled(draw):
    """The real file with random damage: cells replaced, rows cut or dropped, bytes inserted."""
    rows = list(_REAL[: draw(st.integers(0, 200))])
    for _ in range(draw(st.integers(0, 4))):
        if not rows:
            break
        i = draw(st.integers(0, len(rows) - 1))
        kind = draw(st.sampled_from(["cell", "cut", "drop", "text", "jump"]))
        cells = rows[i].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        if kind == "cell":
            cells[j] = draw(st.sampled_from(["", "nan", "inf", "-inf", "1e400", " ", "x", "0", "1e9"]))
        elif kind == "cut":
            cells = cells[:j]
        elif kind == "jump":
            try:
                cells[j] = str(float(cells[j]) + draw(st.floats(-1e5, 1e5)))
            except ValueError:  # an earlier mutation already broke this cell
                pass
        elif kind == "text":
            cells[j] = draw(st.text(max_size=8))
        rows[i] = ",".join(cells) if kind != "drop" else ""
    return ("\n".join(rows)).encode("utf-8", "surrogatepass") if draw(st.booleans()) else draw(st.binary(max_size=64))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(content=_mangled(), repair=st.booleans())
def test_fuzz_bad_files_give_only_symfish_errors(tmp_path, content, repair):
    path = tmp_path / "fuzz.csv"
    path.write_bytes(content)
    try:
        rec = read_markers(path, 60, SCALE, repair=repair)
    except SymfishError:
        return
    assert np.isfinite(rec.xy).all()
