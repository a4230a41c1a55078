"""3-D point-to-point on paper_fish_3d: depth and heading control, 3-D path length, plots, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.infra.errors import SimulationError
from symfish.studies.p2p import BASELINE, format_table, run_p2p
from symfish.swim import metrics as M
from symfish.swim.control import HeadingController
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import simulate

START, TARGET = (0.0, 0.0, 0.0), (0.0, 1.5, -0.2)  # 0.2 m deeper, 90° to the fish's left


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("p2p3d")
    return run_p2p(
        ["lh-cubic"],
        out,
        model="paper_fish_3d",
        start=START,
        target=TARGET,
        max_time_s=14.0,
        formats=("csv", "nc"),
        command="test p2p 3d",
    ), out


def test_reaches_a_target_deeper_and_to_the_side(study):
    s, _ = study
    row, swim = s.row("lh-cubic"), s.swims["lh-cubic"]
    assert row.arrived and row.time_s < 14.0
    assert np.linalg.norm(swim.com[-1] - np.array(TARGET)) <= 0.03  # the 3-D stopping rule
    assert swim.com.shape[1] == 3 and swim.com[:, 2].min() < -0.17  # it dived
    assert np.abs(swim.q[:, 4]).max() < 0.6 and np.abs(swim.q[:, 5]).max() < 0.9  # pitch, roll bounded


def test_reports_the_3d_path_length_deviation_and_index(study):
    s, _ = study
    row = s.row("lh-cubic")
    straight = float(np.linalg.norm(np.subtract(TARGET, START)))
    assert s.straight_m == pytest.approx(straight, rel=1e-12)
    path = s.paths["lh-cubic"]
    assert path.shape[1] == 3 and np.allclose(path[-1], TARGET)  # closed to the target
    eq18 = float(np.sqrt((np.diff(path, axis=0) ** 2).sum(axis=1)).sum())  # eq 18 with z
    assert row.path_length_m == pytest.approx(eq18, rel=1e-12)
    assert row.path_length_m > straight and row.path_length_m > M.path_length(path[:, :2])
    assert row.deviation_percent == pytest.approx((eq18 - straight) / straight * 100, rel=1e-9)
    assert (row.pi_percent is None) == (not s.arrived[BASELINE])  # PI only against an arrived baseline
    assert "lh-cubic" in format_table(s)


def test_plots_and_dataset(study):
    s, out = study
    assert (out / "p2p.png").read_bytes().startswith(b"\x89PNG") and (out / "p2p.png").stat().st_size > 50_000
    ds = s.to_dataset()
    assert {"com_z", "pitch", "roll"} <= set(ds.data_vars)
    assert ds.attrs["target_z_m"] == -0.2 and ds.attrs["start_z_m"] == 0.0


def test_side_view_draws_the_swims_across_the_side_it_names(study, tmp_path, monkeypatch):
    """The target lies to the side (y): the side view is y–z for the paths too, not only for the line."""
    from symfish.studies import p2p_plots

    figs = []
    monkeypatch.setattr(p2p_plots, "save", lambda fig, path: figs.append(fig) or path)
    s, _ = study
    p2p_plots.p2p_figure(s, tmp_path / "p2p.png")
    side = next(ax for ax in figs[0].axes if ax.get_title() == "side view (y–z)")
    path = s.paths["lh-cubic"]
    drawn = [ln for ln in side.get_lines() if len(ln.get_xdata()) == len(path)]
    assert drawn and np.allclose(drawn[0].get_xdata(), path[:, 1]) and np.allclose(drawn[0].get_ydata(), path[:, 2])


def test_positive_pitch_offset_dives():
    """Sign convention of the depth channel: a target far below → tail pitched down (ε > 0), the fish dives."""
    ctrl = HeadingController(target_m=(3.0, 0.0, -1.0))
    fish = build_fish("paper_fish_3d", "lh-cubic", mode="torque", controller=ctrl)
    r = simulate(
        fish.system,
        wave_params(fish.model, SwimWave("lh-cubic", 1.1, 0.95, 0.1)),
        5.0,
        dt_s=1e-3,
        method="rk4",
        compiled=False,
    )
    tail_pitch = r.q[:, r.n_base + 3]  # joint_kinds sign −1: q = wave + ε
    assert tail_pitch[r.t > 1].mean() > 0.1
    assert r.com[-1, 2] < r.com[0, 2] - 0.03 and r.q[r.t > 2, 4].mean() > 0.05  # deeper, nose down


def test_planar_fish_refuses_a_3d_point():
    with pytest.raises(SimulationError, match="planar fish swims in the plane"):
        run_p2p(["lh-cubic"], model="paper_fish", start=(0.5, 0.0297), target=(0.9, 0.3, -0.2))
