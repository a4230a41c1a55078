"""3-D chain fits: the yaw/pitch chain on a 3-D midline; planar chains unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symfish.gait.chord3d import chord_spatial_motion
from symfish.gait.motion import build_joint_motion, evaluate_motion
from symfish.gait.motion3d import build_spatial_motion, spatial_fit_function
from symfish.gait.spatial import points_function, spatial_chain
from symfish.infra.errors import GaitError
from symfish.model import load_model
from symfish.swim.motion import chord_joint_motion, wave_joint_motion
from symfish.waves import wave_for

T = np.linspace(0.0, 1.0 / 1.1, 40)


@pytest.fixture(scope="module")
def fish3d():
    return load_model("paper_fish_3d")


def unit_end_miss(chain, wave, q):
    """Largest distance (m) of the units' far ends to the 3-D midline, over all samples."""
    P = points_function(chain)
    ends = [u[-1] for u in chain.units]
    worst = 0.0
    for k, t in enumerate(T):
        pts = np.asarray(P(q[k]))[:, ends]
        h_y, h_z = wave.components(pts[0], t)
        worst = max(worst, float(np.hypot(pts[1] - h_y, pts[2] - h_z).max()))
    return worst


def test_paper_fish_3d_units_are_its_universal_joints(fish3d):
    chain = spatial_chain(fish3d)
    assert chain.kinds == ("yaw", "pitch", "yaw", "pitch")
    assert chain.units == ((0, 1), (2, 3))


@pytest.mark.parametrize("family", ["helical", "nurbs3d-cubic", "lh-cubic+roll"])
def test_chain_fit_puts_the_joints_on_the_3d_midline(fish3d, family):
    chain = spatial_chain(fish3d)
    extra = {"roll": 0.6, "c3": 0.346} if "roll" in family else {}
    wave = wave_for(fish3d.body_length_m, family, extra)
    q, _, _ = evaluate_motion(build_spatial_motion(chain, family, wave.L), T, wave.p)
    assert np.abs(q[:, [1, 3]]).max() > 0.05  # the pitch joints work
    assert unit_end_miss(chain, wave, q) <= 1e-9
    _, miss = spatial_fit_function(chain, family, wave.L).map(T.size)(T.reshape(1, -1), wave.p)
    assert float(np.asarray(miss).max()) <= 1e-12


def test_planar_family_leaves_pitch_joints_at_zero(fish3d):
    wave = wave_for(fish3d.body_length_m)
    for method in ("chord", "chain"):
        q, dq, ddq = evaluate_motion(wave_joint_motion(fish3d, wave.family, method=method), T, wave.p)
        assert q.shape == (T.size, 4)
        assert not np.any(q[:, [1, 3]]) and not np.any(ddq[:, [1, 3]])
        assert np.abs(q[:, 2]).max() > 0.2


def test_wave_rolled_to_vertical_leaves_yaw_joints_at_zero(fish3d):
    wave = wave_for(fish3d.body_length_m, "lh-cubic+roll", {"roll": math.pi / 2, "c3": 0.346})
    for method in ("chord", "chain"):
        q, _, _ = evaluate_motion(wave_joint_motion(fish3d, wave.family, method=method), T, wave.p)
        assert np.abs(q[:, [0, 2]]).max() <= 1e-15 and np.abs(q[:, 3]).max() > 0.2


def test_handedness_mirrors_the_pitch_joints(fish3d):
    right = wave_for(fish3d.body_length_m, "helical")
    left = right.replace(handedness=-1.0)
    for method in ("chord", "chain"):
        motion = wave_joint_motion(fish3d, "helical", method=method)
        qr, ql = evaluate_motion(motion, T, right.p)[0], evaluate_motion(motion, T, left.p)[0]
        np.testing.assert_allclose(qr[:, [0, 2]], ql[:, [0, 2]], atol=1e-13)
        np.testing.assert_allclose(qr[:, [1, 3]], -ql[:, [1, 3]], atol=1e-13)


def test_chord_fit_is_close_to_the_chain_fit(fish3d):
    wave = wave_for(fish3d.body_length_m, "helical")
    qc = evaluate_motion(wave_joint_motion(fish3d, "helical", method="chord"), T, wave.p)[0]
    qn = evaluate_motion(wave_joint_motion(fish3d, "helical", method="chain"), T, wave.p)[0]
    assert np.abs(qc - qn).max() <= 0.1 * np.abs(qn).max()


def test_planar_chain_through_the_3d_fits_is_the_planar_fit():
    model = load_model("paper_fish")
    chain = spatial_chain(model)
    assert chain.units == ((0,), (1,))
    wave = wave_for(model.body_length_m)
    q_planar = evaluate_motion(build_joint_motion(model, wave), T, wave.p)
    q_spatial = evaluate_motion(build_spatial_motion(chain, wave.family, wave.L), T, wave.p)
    for a, b in zip(q_planar, q_spatial, strict=True):
        np.testing.assert_allclose(b, a, atol=1e-12 * np.abs(a).max())
    c_planar = evaluate_motion(chord_joint_motion(model, wave.family), T, wave.p)
    c_spatial = evaluate_motion(chord_spatial_motion(chain, wave.family, wave.L), T, wave.p)
    for a, b in zip(c_planar, c_spatial, strict=True):
        np.testing.assert_allclose(b, a, atol=1e-13 * np.abs(a).max())


@pytest.mark.parametrize("method", ["chord", "chain"])
def test_3d_motion_derivatives_match_finite_differences(fish3d, method):
    wave = wave_for(fish3d.body_length_m, "helical")
    motion = wave_joint_motion(fish3d, "helical", method=method)
    e = 1e-5
    q, dq, ddq = evaluate_motion(motion, T, wave.p)
    qp, dqp, _ = evaluate_motion(motion, T + e, wave.p)
    qm, dqm, _ = evaluate_motion(motion, T - e, wave.p)
    np.testing.assert_allclose(dq, (qp - qm) / (2 * e), atol=1e-7 * np.abs(dq).max())
    np.testing.assert_allclose(ddq, (dqp - dqm) / (2 * e), atol=1e-6 * np.abs(ddq).max())


def test_yaw_only_model_refuses_a_3d_wave():
    with pytest.raises(GaitError, match="needs pitch joints"):
        wave_joint_motion(load_model("paper_fish"), "helical")
    with pytest.raises(GaitError, match="method"):
        wave_joint_motion(load_model("paper_fish"), "lh-cubic", method="spline")
