"""Measured-kinematics gait: a synthetic fish with known joint motion, the real recordings, the CasADi series."""

from __future__ import annotations

import math

import numpy as np
import pytest

from symfish.gait.chain import planar_chain
from symfish.markers import Recording
from symfish.markers.gait import fourier_basis, fourier_motion, measured_gait
from symfish.markers.midline import chain_polyline
from symfish.model import load_model

MODEL = load_model("srl_tendon_fish")
CHAIN = planar_chain(MODEL)
F = 1.2
# a travelling wave of joint angles: amplitude falling along the tail, phase lag 0.6 rad per joint
COEFFS = np.array([[0.0, 0.30 * math.cos(0.6 * j), 0.30 * math.sin(0.6 * j)] for j in range(5)])
COEFFS[:, 1:] *= np.array([1.0, 0.6, 0.45, 0.35, 0.3])[:, None]


def _synthetic_recording(noise_m: float = 0.0, seed: int = 0) -> Recording:
    """Markers on the chain (head 0 and 0.142 m, one per tail link, the fin tip), swimming at 0.1 m/s.

    ``noise_m`` goes on the tail markers only: noise on the head markers turns the head axis
    (2 mm on markers 0.142 m apart ≈ 0.02 rad), which moves the tail by ≈ 10 mm in the head
    frame — measured: an 8 mm series residual with 2 mm noise on every marker.
    """
    t = np.arange(360) / 60.0
    q = fourier_basis(t, F, 1) @ COEFFS.T
    V = chain_polyline(CHAIN, q)  # head frame: x behind the nose, y lateral
    mids = (V[:, 2:-1] + V[:, 3:]) / 2  # tail link centres
    local = np.concatenate(
        [V[:, :1], np.stack([np.full(len(t), 0.142), np.zeros(len(t))], 1)[:, None], mids, V[:, -1:]], axis=1
    )  # N × 8 × 2
    yaw = 0.05 * np.sin(2 * math.pi * F * t)  # the head's recoil
    e = np.stack([np.cos(yaw), np.sin(yaw)], 1)
    n = np.stack([-e[:, 1], e[:, 0]], 1)
    nose = np.stack([0.1 * t, 0.005 * np.sin(2 * math.pi * F * t)], 1)
    xy = nose[:, None] - local[..., :1] * e[:, None] - local[..., 1:] * n[:, None]
    xy[:, 2:] += np.random.default_rng(seed).normal(0, noise_m, xy[:, 2:].shape)  # tail markers only
    return Recording("synthetic", 60.0, xy, (0, 1), 1.0, "")


def test_synthetic_joint_motion_is_recovered():
    g = measured_gait(_synthetic_recording(), MODEL)
    assert g.f_hz == pytest.approx(F, abs=0.01)
    assert g.order == 1
    # a cubic midline cannot follow a kinked 5-link polyline exactly: each joint angle may be off
    # by a few degrees (measured 0.07 rad at most), but the body is where it was to ~1 mm
    assert g.midline_residual_mm < 0.5
    true_q = fourier_basis(g.t, F, 1) @ COEFFS.T
    assert np.abs(g.angles(g.t) - true_q).max() < 0.1
    got, true = chain_polyline(CHAIN, g.angles(g.t)), chain_polyline(CHAIN, true_q)
    shift = np.linalg.norm(got - true, axis=2)
    # the tip follows the fin marker's lateral position (issue 20), offset-free: the recording's mean
    # lateral offsets are removed over 7.2 beats, a 2.2 mm bias on the true tip's
    tip_error = (got[:, -1, 1] - got[:, -1, 1].mean()) - (true[:, -1, 1] - true[:, -1, 1].mean())
    assert np.abs(tip_error).max() < 2e-4
    assert shift.max() < 2.8e-3 and np.sqrt((shift**2).mean()) < 1.3e-3  # measured 2.60 / 1.23 mm (was 2.47 / 1.14)


def test_noise_gives_a_residual_at_the_noise_level():
    g = measured_gait(_synthetic_recording(noise_m=0.002, seed=3), MODEL)
    assert 0.8 < g.residual_mm < 3.0  # 2 mm per coordinate noise, smoothed by the fits
    assert np.abs(g.angles(g.t) - fourier_basis(g.t, F, 1) @ COEFFS.T).max() < 0.12


def test_real_recordings_give_smooth_periodic_gaits(fishsim):
    for rec in fishsim.values():
        g = measured_gait(rec, MODEL)
        assert 1 <= g.order <= 6
        assert g.midline_residual_mm < 3.0  # README: cubic midline 0.8–2.6 mm
        assert g.frame_residual_mm < 4.0
        assert g.frame_residual_mm < g.residual_mm < 10.0
        assert g.residual_mm <= 1.05 * min(g.residual_by_order_mm) + 1e-12


def test_fourier_motion_matches_the_series_and_its_derivatives():
    g = measured_gait(_synthetic_recording(), MODEL)
    fn = fourier_motion(5, 3)
    p = g.params(3)
    for t in (0.0, 0.37, 2.9):
        q, dq, ddq = (np.asarray(v).ravel() for v in fn(t, p))
        assert np.allclose(q, g.angles(np.array([t]))[0], atol=1e-14)
        h = 1e-5
        qp, qm = (np.asarray(fn(t + s, p)[0]).ravel() for s in (h, -h))
        assert np.allclose(dq, (qp - qm) / (2 * h), atol=1e-8)
        dp, dm = (np.asarray(fn(t + s, p)[1]).ravel() for s in (h, -h))
        assert np.allclose(ddq, (dp - dm) / (2 * h), atol=1e-6)


def test_replayed_tip_follows_the_fin_marker_on_every_recording(fishsim):
    """Issue 20 item 3: the series' chain tip swings with marker 8 (fundamental at f): amplitude within
    3 %, phase within 5° (the cubic midline alone gave 82–104 % and up to 8° of lag)."""
    from symfish.identify.beat import harmonic
    from symfish.markers.midline import body_frames

    for name, rec in fishsim.items():
        g = measured_gait(rec, MODEL)
        fin = body_frames(rec, CHAIN).y[:, -1]
        tip = chain_polyline(CHAIN, g.angles(rec.t))[:, -1, 1]
        (a_fin, p_fin), (a_tip, p_tip) = harmonic(rec.t, fin, g.f_hz), harmonic(rec.t, tip, g.f_hz)
        assert a_tip == pytest.approx(a_fin, rel=0.03), name
        assert abs(math.degrees((p_tip - p_fin + math.pi) % (2 * math.pi) - math.pi)) < 5.0, name


def test_tip_on_marker_puts_the_tip_there_and_keeps_the_other_angles():
    from symfish.infra.errors import MarkerError
    from symfish.markers.midline import tip_on_marker

    q = fourier_basis(np.linspace(0, 1, 40), F, 1) @ COEFFS.T
    y = 0.8 * chain_polyline(CHAIN, q)[:, -1, 1] + 0.01
    out = tip_on_marker(CHAIN, q, y)
    assert np.allclose(chain_polyline(CHAIN, out)[:, -1, 1], y, atol=1e-12)
    assert np.array_equal(out[:, :-1], q[:, :-1])
    far = y.copy()
    far[7] = chain_polyline(CHAIN, q)[7, -2, 1] + 1.01 * CHAIN.lengths_m[-1]
    with pytest.raises(MarkerError, match="out of the last link's reach"):
        tip_on_marker(CHAIN, q, far, "f.csv")
