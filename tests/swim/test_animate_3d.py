"""Animations of a 6-DOF swim: top and side views, widths across the flow, the files' mode."""

from __future__ import annotations

import stat

import numpy as np
import pytest
from PIL import Image

import symfish.studies.animate as animate
from symfish.model import load_model
from symfish.studies import run_swim


@pytest.fixture(scope="module")
def swim3d(tmp_path_factory):
    """Issue 21: `swim paper_fish_3d --animate` was refused after the swim, leaving an empty folder."""
    out = tmp_path_factory.mktemp("swim3d")
    rep = run_swim(out, model="paper_fish_3d", duration_s=1.0, animate=True, formats=("csv", "nc"))
    return rep, out


def test_a_6dof_swim_is_animated_with_a_side_view(swim3d):
    rep, out = swim3d
    gif = out / "swim.gif"
    assert gif in rep.files
    with Image.open(gif) as im:
        assert im.n_frames == 16 and im.size[0] > 1.5 * im.size[1]  # top and side side by side


def test_the_gif_has_every_other_files_mode(swim3d):
    _, out = swim3d
    mode = stat.S_IMODE((out / "swim.csv").stat().st_mode)
    assert stat.S_IMODE((out / "swim.gif").stat().st_mode) == mode and mode & 0o044


def test_the_top_view_draws_each_link_across_the_flow(swim3d, tmp_path, monkeypatch):
    rep, out = swim3d
    model = load_model("paper_fish_3d")
    width = np.array([link.section_m[0] for link in model.links])
    span = np.array([link.span_m for link in model.links])
    assert not np.allclose(width, span)  # the fin: 1 cm thick, 13 cm tall
    drawn = []
    real = animate._outline
    monkeypatch.setattr(animate, "_outline", lambda *a: drawn.append(a[4]) or real(*a))
    ds = rep.to_dataset()
    assert np.array_equal(ds["link_width"].values, width)
    animate.animate_dataset(ds, tmp_path / "a.gif", fps=2.0)
    n = len(model.links)
    frame = np.array(drawn[: 2 * n])
    assert np.array_equal(frame[:n], width)  # top view: width
    assert np.array_equal(frame[n:], span)  # side view: the vertical extent
