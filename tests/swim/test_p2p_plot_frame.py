"""p2p.png frames every path (issue 21: a family that did not arrive was clipped off the figure)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from symfish.studies import p2p_plots


def _study(d: int) -> SimpleNamespace:
    t = np.linspace(0.0, 1.0, 50)[:, None]
    start, target = np.zeros(d), np.r_[1.0, 0.5, -0.2][:d]
    arrived = start + t * (target - start)
    wandered = np.hstack([3.0 * t, -2.0 * t, -0.9 * t][:d])  # far off, did not arrive
    rows = [SimpleNamespace(family="lh-cubic", arrived=True), SimpleNamespace(family="sine", arrived=False)]
    return SimpleNamespace(
        start=tuple(start),
        target=tuple(target),
        paths={"lh-cubic": arrived, "sine": wandered},
        rows=rows,
        arrived={"lh-cubic": True, "sine": False},
        swims={},
        best=lambda: rows[0],
    )


@pytest.mark.parametrize("d", [2, 3])
def test_every_path_lies_inside_its_axes(d: int, tmp_path, monkeypatch) -> None:
    figs = []
    monkeypatch.setattr(p2p_plots, "save", lambda fig, path: figs.append(fig) or path)
    study = _study(d)
    p2p_plots.p2p_figure(study, tmp_path / "p2p.png")
    views = [ax for ax in figs[0].axes if ax.name != "3d" and ax.get_xlabel().endswith("(m)")]
    assert views
    for ax in views:
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        for line in ax.get_lines():
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            assert x.min() >= x0 and x.max() <= x1 and y.min() >= y0 and y.max() <= y1, ax.get_title()
