"""IK: exact recovery, limits, QP = closed form when no limit is active, peers, errors."""

from __future__ import annotations

import copy
import math
import tomllib

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from symfish.gait import (
    IKOptions,
    build_qp_ik,
    fit_closed_form,
    gait_from_angles,
    head_pose,
    is_periodic,
    planar_chain,
    sample_times,
    solve_gait,
)
from symfish.infra.errors import GaitError
from symfish.model import bundled_model_path, parse_model
from symfish.waves import make_wave
from tests.helpers.gait import polyline_angles

T = sample_times(1 / 1.1, 200.0)


def test_closed_form_recovers_a_chain_drawn_midline(model, polyline):
    q = fit_closed_form(model, polyline, T)
    p = polyline.params
    assert np.abs(q - polyline_angles(T, p["a1"], p["a2"], p["f"], p["lag"])).max() <= 1e-9


@pytest.mark.parametrize("method", ["closed-form", "qp"])
@pytest.mark.parametrize("stations", [0, 2])
def test_gait_residual_is_zero_on_a_representable_wave(model, polyline, method, stations):
    gait = solve_gait(model, polyline, rate_hz=200.0, method=method, options=IKOptions(stations=stations))
    p = polyline.params
    exact = polyline_angles(gait.t, p["a1"], p["a2"], p["f"], p["lag"])
    assert gait.max_residual_m <= 1e-9
    assert np.abs(gait.q - exact).max() <= 1e-9
    assert gait.periodic and not gait.any_limit_active


@pytest.mark.parametrize("backend", ["osqp", "qpsolvers"])
def test_qp_equals_closed_form_when_no_limit_is_active(model, cubic, backend):
    t = T[:60] if backend == "qpsolvers" else T
    ik = build_qp_ik(model, cubic, IKOptions(fast_path=False, backend=backend))
    q, active = ik.solve(t)
    assert not active.any() and ik.solver_calls >= len(t)
    assert np.abs(q - fit_closed_form(model, cubic, t)).max() <= 1e-8


def test_fast_path_matches_solver(model, cubic):
    slow = build_qp_ik(model, cubic, IKOptions(fast_path=False)).solve(T)[0]
    fast_ik = build_qp_ik(model, cubic, IKOptions(fast_path=True))
    fast = fast_ik.solve(T)[0]
    assert fast_ik.solver_calls == 0
    assert np.abs(fast - slow).max() <= 1e-8


def test_limits_are_respected_when_active(model, big_cubic):
    gait = solve_gait(model, big_cubic, rate_hz=500.0)
    chain = planar_chain(model)
    lo, hi = np.array(chain.angle_min_rad), np.array(chain.angle_max_rad)
    assert gait.active.any()
    assert (gait.q >= lo - 1e-12).all() and (gait.q <= hi + 1e-12).all()
    steps = np.abs(np.diff(np.vstack([gait.q, gait.q[:1]]), axis=0))  # wraps around the period
    dt = gait.t[1] - gait.t[0]
    assert (steps <= np.array(chain.max_speed_rad_s) * dt + 1e-9).all()
    assert (np.abs(gait.dq) <= np.array(chain.max_speed_rad_s) + 1e-6).all()
    free = solve_gait(model, big_cubic, rate_hz=500.0, method="closed-form")
    assert np.abs(free.q).max() > 0.9  # the limits did bind
    assert gait.max_residual_m > free.max_residual_m


def test_constrained_sample_matches_scipy_least_squares(model, big_cubic):
    """One sample with an active angle bound: the GN/QP fit equals a bounded nonlinear LSQ."""
    ik = build_qp_ik(model, big_cubic, IKOptions(speed_limits=False))
    chain = planar_chain(model)
    lo, hi = np.array(chain.angle_min_rad), np.array(chain.angle_max_rad)
    free = fit_closed_form(model, big_cubic, T)
    k = int(np.argmax(np.abs(free).max(axis=1)))
    q, active = ik.solve_sample(float(T[k]), free[k], lo, hi)
    assert active.any()
    ref = least_squares(
        lambda x: ik.linearise(x, float(T[k]))[0],
        np.clip(free[k], lo, hi),
        jac=lambda x: ik.linearise(x, float(T[k]))[1],
        bounds=(lo, hi),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    assert np.abs(q - ref.x).max() <= 1e-7


def test_speed_limit_option_and_periodicity(model, cubic):
    slow = solve_gait(model, cubic, rate_hz=500.0, options=IKOptions(max_speed_rad_s=2.0))
    assert slow.any_limit_active and np.abs(slow.dq).max() <= 2.0 + 1e-9
    assert is_periodic(cubic, 1 / 1.1) and not is_periodic(cubic, 0.5)
    sinc = make_wave("sinc", L=0.45, k=2 * math.pi / 0.45, f=1.1)
    assert not is_periodic(sinc, 1 / 1.1)
    gait = solve_gait(model, sinc, rate_hz=100.0)
    assert not gait.periodic and np.isfinite(gait.q).all()


def test_bad_input_raises_gait_error(model, cubic):
    with pytest.raises(GaitError, match="rate_hz"):
        solve_gait(model, cubic, rate_hz=0.0)
    with pytest.raises(GaitError, match="rate_hz"):
        solve_gait(model, cubic, rate_hz=float("nan"))
    with pytest.raises(GaitError, match="method"):
        solve_gait(model, cubic, method="magic")
    with pytest.raises(GaitError, match="max_speed_rad_s"):
        solve_gait(model, cubic, options=IKOptions(max_speed_rad_s=-1.0))
    with pytest.raises(GaitError, match="non-finite"):
        fit_closed_form(model, cubic, np.array([0.0, np.inf]))
    gait = solve_gait(model, cubic, rate_hz=50.0)
    with pytest.raises(GaitError, match="unknown joint"):
        gait.joint_index("fin")
    assert gait.joint_index("tail_yaw") == 1
    with pytest.raises(GaitError, match="uniform"):
        gait_from_angles([0.0, 0.1, 0.3, 0.4], np.zeros((4, 2)), gait.joint_names)


def test_non_planar_chain_is_refused(model):
    data = copy.deepcopy(tomllib.loads(bundled_model_path("paper_fish").read_text()))
    data["joints"][1]["alpha_rad"] = 0.5
    with pytest.raises(GaitError, match="alpha_rad"):
        planar_chain(parse_model(data))


def test_gait_arrays_are_read_only(model, cubic):
    gait = solve_gait(model, cubic, rate_hz=50.0)
    with pytest.raises(ValueError):
        gait.q[0, 0] = 1.0


def test_spliced_second_pass_equals_a_full_one(model, big_cubic):
    ik = build_qp_ik(model, big_cubic)
    first, _ = ik.solve(T)
    full, active_full = ik.solve(T, start=first[0], q_prev=first[-1])
    spliced, active = ik.solve(T, start=first[0], q_prev=first[-1], reference=first)
    assert np.abs(full - spliced).max() <= 1e-10
    assert (active == active_full).all()


@settings(max_examples=15, deadline=None)
@given(c1=st.floats(0.0, 0.3), c3=st.floats(0.0, 0.5), wavelength=st.floats(0.3, 1.0), f=st.floats(0.3, 2.5))
# found by hypothesis: no limit active (steps 5.2398 rad/s), the spline's dq 5.2411 > 5.24
@example(c1=0.236328125, c3=0.0, wavelength=0.8055292111152661, f=0.9935425350384699)
def test_any_moderate_wave_gives_a_finite_gait_within_limits(model, c1, c3, wavelength, f):
    # "Moderate": the midline's peak slope (tail amplitude × k) stays below 1; steeper
    # midlines are ones the chain cannot reach, which is a GaitError by design.
    amplitude = c1 * 0.45 + 0.01736 * 0.45**2 + c3 * 0.45**3
    assume(amplitude * 2 * math.pi / wavelength <= 1.0)
    wave = make_wave("lh-cubic", L=0.45, c1=c1, c2=0.01736, c3=c3, k=2 * math.pi / wavelength, f=f)
    gait = solve_gait(model, wave, rate_hz=100.0)
    chain = planar_chain(model)
    assert np.isfinite(gait.q).all() and np.isfinite(gait.dq).all() and np.isfinite(gait.ddq).all()
    assert (np.abs(gait.q) <= 0.9 + 1e-12).all()
    assert np.isfinite(gait.residual_m).all()
    if not gait.any_limit_active:
        free = fit_closed_form(model, wave, gait.t)
        assert np.abs(free - gait.q).max() <= 1e-8
    assert (np.abs(gait.dq) <= np.array(chain.max_speed_rad_s) + 1e-6).all()


@pytest.mark.parametrize("method", ["closed-form", "qp"])
def test_chord_head_recovers_a_recoiling_chain(model, recoiling, method):
    """head="chord": the midline is expressed in the head frame; joint angles are recovered."""
    p = recoiling.params
    exact = polyline_angles(T, p["a1"], p["a2"], p["f"], p["lag"])
    gait = solve_gait(model, recoiling, rate_hz=200.0, method=method, options=IKOptions(head="chord"))
    assert np.abs(gait.q - exact).max() <= 1e-9 and gait.max_residual_m <= 1e-9
    y0, phi0 = head_pose(model, recoiling, T, "chord")
    w = 2 * math.pi * p["f"] * T
    assert np.abs(y0 - 0.01 * np.sin(w + 1.3)).max() <= 1e-12
    assert np.abs(phi0 - 0.1 * np.sin(w + 0.4)).max() <= 1e-9
    axis = solve_gait(model, recoiling, rate_hz=200.0, method=method)
    assert axis.max_residual_m > 1e-3 and np.abs(axis.q - exact).max() > 1e-2


def test_chord_head_on_a_smooth_wave(model, cubic):
    chord = solve_gait(model, cubic, rate_hz=200.0, options=IKOptions(head="chord"))
    free = fit_closed_form(model, cubic, chord.t, head="chord")
    assert np.abs(chord.q - free).max() <= 1e-8
    axis = solve_gait(model, cubic, rate_hz=200.0)
    assert chord.max_residual_m < axis.max_residual_m
    with pytest.raises(GaitError, match="head"):
        solve_gait(model, cubic, options=IKOptions(head="tail"))
