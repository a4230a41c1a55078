"""The gait stage on a chain with pitch joints: QP IK with limits, residuals, plots, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.gait import IKOptions, build_qp_ik, fit_closed_form, midline_residual, solve_gait
from symfish.gait.chain import planar_chain
from symfish.gait.fit3d import midline_residual_3d
from symfish.gait.plots import plot_midline
from symfish.gait.spatial import spatial_chain
from symfish.infra.errors import GaitError
from symfish.model import load_model
from symfish.waves import wave_for


@pytest.fixture(scope="module")
def fish3d():
    return load_model("paper_fish_3d")


def test_qp_without_active_limits_is_the_closed_form_on_the_midline(fish3d):
    wave = wave_for(fish3d.body_length_m, "helical")
    qp = solve_gait(fish3d, wave, rate_hz=200.0)
    cf = solve_gait(fish3d, wave, rate_hz=200.0, method="closed-form")
    assert not qp.any_limit_active
    np.testing.assert_allclose(qp.q, cf.q, atol=1e-9)
    ik = build_qp_ik(fish3d, wave)
    worst = max(np.abs(ik.linearise(q, t)[0]).max() for q, t in zip(qp.q, qp.t, strict=True))
    assert worst <= 1e-9  # the units' far ends are on the 3-D midline
    np.testing.assert_allclose(qp.residual_m, cf.residual_m, atol=1e-9)
    assert 1e-4 < qp.max_residual_m < 0.01  # the head on the axis and the brackets cost mm


@pytest.mark.parametrize("backend", ["osqp", "qpsolvers"])
def test_qp_keeps_angle_and_speed_limits_of_the_pitch_joints(fish3d, backend):
    wave = wave_for(fish3d.body_length_m, "helical", {"c3": 1.1})
    free = fit_closed_form(fish3d, wave, np.linspace(0, 1 / 1.1, 50))
    assert np.abs(free[:, 3]).max() > 0.55  # the wave asks more than tail_pitch's 0.5 rad
    gait = solve_gait(fish3d, wave, rate_hz=100.0, options=IKOptions(backend=backend))
    chain = spatial_chain(fish3d)
    lo, hi = np.array(chain.angle_min_rad), np.array(chain.angle_max_rad)
    assert gait.any_limit_active and gait.active[:, 3].any()
    assert np.all(gait.q >= lo - 1e-12) and np.all(gait.q <= hi + 1e-12)
    step = np.abs(np.diff(np.vstack([gait.q, gait.q[:1]]), axis=0))
    assert np.all(step <= np.array(chain.max_speed_rad_s) / gait.rate_hz + 1e-9)


def test_3d_residual_of_a_planar_chain_is_the_planar_residual():
    model = load_model("paper_fish")
    wave = wave_for(model.body_length_m)
    t = np.linspace(0.0, 0.9, 30)
    q = fit_closed_form(model, wave, t)
    for stations in (0, 3):
        planar = midline_residual(planar_chain(model), wave, t, q, stations)
        spatial = midline_residual_3d(spatial_chain(model), wave, t, q, stations)
        np.testing.assert_allclose(spatial, planar, rtol=1e-9, atol=1e-15)


def test_planar_family_on_the_3d_fish_keeps_pitch_at_zero(fish3d):
    gait = solve_gait(fish3d, wave_for(fish3d.body_length_m), rate_hz=200.0)
    assert not gait.q[:, [1, 3]].any() and np.abs(gait.q[:, 2]).max() > 0.2


def test_refusals_name_the_problem(fish3d):
    with pytest.raises(GaitError, match="needs pitch joints"):
        solve_gait(load_model("paper_fish"), wave_for(0.45, "helical"), rate_hz=100.0)
    with pytest.raises(GaitError, match="head on the body axis"):
        solve_gait(fish3d, wave_for(fish3d.body_length_m, "helical"), rate_hz=100.0, options=IKOptions(head="chord"))


def test_closed_form_converges_far_beyond_the_joint_limits(fish3d):
    """A tail circling 0.36 m (0.8 L) off the axis: the aimed Newton start still converges."""
    big = wave_for(fish3d.body_length_m, "helical", {"c3": 4.0})
    t = np.linspace(0.0, 0.9, 25)
    q = fit_closed_form(fish3d, big, t)  # GaitError if a unit's end missed by > 1e-9 L
    assert np.abs(q[:, 3]).max() > 1.2
    ik = build_qp_ik(fish3d, big, IKOptions(angle_limits=False))
    assert max(np.abs(ik.linearise(qk, tk)[0]).max() for qk, tk in zip(q, t, strict=True)) <= 1e-9


def test_3d_midline_plot_has_top_and_side_views(fish3d, tmp_path):
    wave = wave_for(fish3d.body_length_m, "helical")
    gait = solve_gait(fish3d, wave, rate_hz=100.0)
    path = plot_midline(fish3d, wave, gait, tmp_path / "midline.png")
    assert path.stat().st_size > 10_000
