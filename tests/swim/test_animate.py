"""Animations of a saved swim: frame count and size, and the fish drawn where the simulation puts it."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from PIL import Image

from symfish.cli import main
from symfish.infra.errors import ExportError
from symfish.infra.labelled import open_result
from symfish.studies.animate import BODY_COLOUR, HEAD_COLOUR, animate_dataset
from symfish.studies.free_swim import run_swim

FPS = 10.0


@pytest.fixture(scope="module")
def swim(tmp_path_factory):
    out = tmp_path_factory.mktemp("swim")
    rep = run_swim(out, duration_s=1.5, dt_s=2e-3, formats=("nc",))
    return rep, out


@pytest.fixture(scope="module")
def gif(swim, tmp_path_factory):
    rep, out = swim
    path = tmp_path_factory.mktemp("anim") / "swim.gif"
    return animate_dataset(open_result(out / "swim.nc"), path, fps=FPS, size_in=(4.0, 3.0)), rep


def _frame(path, k: int) -> np.ndarray:
    with Image.open(path) as im:
        im.seek(k)
        return np.asarray(im.convert("RGB"), dtype=float)


def _centroid(rgb: np.ndarray, colour: str) -> tuple[float, float, int]:
    want = np.array(to_rgb(colour)) * 255
    mask = np.linalg.norm(rgb - want, axis=2) < 30
    rows, cols = np.nonzero(mask)
    return float(cols.mean()), float(rows.mean()), int(mask.sum())


def test_frame_count_and_size(gif):
    anim, rep = gif
    with Image.open(anim.path) as im:
        assert im.format == "GIF" and im.size == (400, 300) == anim.size_px
        assert im.n_frames == anim.frames == int(rep.result.t[-1] * FPS + 1e-9) + 1 == 16


def test_frames_show_the_head_where_the_simulation_puts_it(gif):
    """Centroid of the head's orange pixels = the head link centre projected through the axes."""
    anim, rep = gif
    track = rep.track
    for k in (0, anim.frames // 2, anim.frames - 1):
        s = int(anim.samples[k])
        assert abs(rep.result.t[s] - k / FPS) < 1e-9
        rgb = _frame(anim.path, k)
        col, row, n = _centroid(rgb, HEAD_COLOUR)
        assert n > 50  # the head is drawn, not a speck
        want = anim.pixel(*track.centre[s, 0])
        assert np.hypot(col - want[0], row - want[1]) < 2.0, (k, (col, row), want)
        assert _centroid(rgb, BODY_COLOUR)[2] > n  # two body links drawn too
    first = _centroid(_frame(anim.path, 0), HEAD_COLOUR)
    last = _centroid(_frame(anim.path, anim.frames - 1), HEAD_COLOUR)
    moved = np.subtract(anim.pixel(*track.centre[int(anim.samples[-1]), 0]), anim.pixel(*track.centre[0, 0]))
    assert np.hypot(*moved) > 5 and np.allclose(np.subtract(last[:2], first[:2]), moved, atol=3)


def test_refusals(swim, tmp_path):
    _, out = swim
    ds = open_result(out / "swim.nc")
    with pytest.raises(ExportError, match=".gif or .mp4"):
        animate_dataset(ds, tmp_path / "a.avi")
    from matplotlib import animation

    if not animation.writers.is_available("ffmpeg"):
        with pytest.raises(ExportError, match="needs ffmpeg"):
            animate_dataset(open_result(out / "swim.nc"), tmp_path / "a.mp4")


def test_cli_animate(swim, tmp_path, capsys):
    _, out = swim
    target = tmp_path / "fish.gif"
    assert main(["animate", str(out / "swim.nc"), "--fps", "4", "--out", str(target)]) == 0
    assert "7 frames" in capsys.readouterr().out
    with Image.open(target) as im:
        assert im.n_frames == 7
    assert main(["animate", str(tmp_path / "missing.nc")]) == 2
    assert "cannot read" in capsys.readouterr().err
