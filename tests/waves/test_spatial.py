"""3-D body waves: helical, rolled plane, 3-D NURBS; planar families unchanged."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.infra.errors import WaveError
from symfish.waves import (
    BUILTIN_FAMILIES,
    SPATIAL_FAMILIES,
    families,
    get_family,
    lighthill,
    make_wave,
    register_family,
)

L = 0.45
K = 2 * math.pi / 0.43
X = np.linspace(0.0, L, 23)[:, None]
T = np.linspace(0.0, 1.0, 17)[None, :]


def test_spatial_families_registered_as_3d_and_planar_ones_not():
    assert set(SPATIAL_FAMILIES) <= set(families())
    assert all(get_family(n).is_3d for n in SPATIAL_FAMILIES)
    assert not any(get_family(n).is_3d for n in BUILTIN_FAMILIES)
    planar = make_wave("lh-cubic", L=L, k=K)
    assert np.shape(planar.h(X, T)) == (23, 17)  # unchanged: no component axis
    h_y, h_z = planar.components(X, T)
    assert np.array_equal(h_y, planar.h(X, T)) and not h_z.any()


@settings(max_examples=15, deadline=None)
@given(c3=st.floats(0.0, 0.5), k=st.floats(0.0, 30.0), hand=st.sampled_from([-1.0, 1.0]))
def test_helical_magnitude_is_the_envelope(c3, k, hand):
    wave = make_wave("helical", L=L, k=k, c3=c3, handedness=hand)
    h = wave.h(X, T)
    a = 0.002 * X + 0.00835 * X**2 + c3 * X**3
    assert h.shape == (23, 17, 2)
    np.testing.assert_allclose(np.hypot(h[..., 0], h[..., 1]), np.broadcast_to(a, (23, 17)), rtol=1e-13, atol=1e-16)


def test_handedness_flips_only_h_z():
    right = make_wave("helical", L=L, k=K, handedness=1)
    left = right.replace(handedness=-1)
    hr, hl = right.h(X, T), left.h(X, T)
    np.testing.assert_array_equal(hr[..., 0], hl[..., 0])
    np.testing.assert_array_equal(hr[..., 1], -hl[..., 1])
    assert np.abs(hr[..., 1]).max() > 0.03


def test_right_handed_helix_turns_positively_about_the_tail_axis():
    """At fixed t, the angle of (h_y, h_z) about +x grows with x for handedness +1."""
    wave = make_wave("helical", L=L, k=K, handedness=1)
    x = np.linspace(0.05, L, 200)
    h = wave.h(x, 0.3)
    turn = np.diff(np.unwrap(np.arctan2(h[:, 1], h[:, 0])))
    np.testing.assert_allclose(turn, K * (x[1] - x[0]), rtol=1e-9)


def test_rolled_plane_by_zero_is_the_planar_wave_and_by_90_deg_moves_h_to_h_z():
    planar = make_wave("lh-cubic", L=L, k=K)
    flat = make_wave("lh-cubic+roll", L=L, k=K, roll=0.0).h(X, T)
    np.testing.assert_array_equal(flat[..., 0], planar.h(X, T))
    np.testing.assert_array_equal(flat[..., 1], 0.0)
    up = make_wave("lh-cubic+roll", L=L, k=K, roll=math.pi / 2).h(X, T)
    np.testing.assert_allclose(up[..., 1], planar.h(X, T), rtol=1e-15, atol=0)
    assert np.abs(up[..., 0]).max() <= 1e-16 * np.abs(planar.h(X, T)).max() * 10


def test_any_planar_family_can_be_rolled_on_first_use():
    name = "anguilliform+roll"
    fam = get_family(name)
    assert fam.is_3d and fam.param_names[-1] == "roll"
    base = make_wave("anguilliform", L=L, k=K)
    rolled = make_wave(name, L=L, k=K, roll=0.3).h(X, T)
    np.testing.assert_allclose(rolled[..., 0], base.h(X, T) * math.cos(0.3), rtol=1e-14)
    np.testing.assert_allclose(rolled[..., 1], base.h(X, T) * math.sin(0.3), rtol=1e-14)
    with pytest.raises(WaveError, match="only a planar family"):
        get_family("helical+roll")


def test_nurbs3d_with_zero_vertical_points_is_the_planar_nurbs():
    planar = make_wave("nurbs-cubic", L=L, k=K, w1=3.0, P2=0.02)
    zeros = {f"Z{i}": 0.0 for i in range(5)}
    spatial = make_wave("nurbs3d-cubic", L=L, k=K, w1=3.0, P2=0.02, **zeros).h(X, T)
    np.testing.assert_allclose(spatial[..., 0], planar.h(X, T), rtol=1e-14, atol=1e-18)
    np.testing.assert_array_equal(spatial[..., 1], 0.0)


def test_nurbs3d_vertical_component_is_its_own_nurbs():
    Z = {f"Z{i}": v for i, v in enumerate([0.0, 0.01, -0.02, 0.03, 0.04])}
    P = {f"P{i}": z for i, z in enumerate([0.0, 0.01, -0.02, 0.03, 0.04])}
    wz = make_wave("nurbs3d-cubic", L=L, k=K, phase_z=0.0, w2=2.0, **Z)
    wp = make_wave("nurbs-cubic", L=L, k=K, w2=2.0, **P)
    np.testing.assert_allclose(wz.h(X, T)[..., 1], wp.h(X, T), rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize("name", ["helical", "lh-cubic+roll", "nurbs3d-quadratic"])
def test_3d_derivatives_match_finite_differences(name):
    wave = make_wave(name, L=L, k=K, **({"roll": 0.7} if "roll" in name else {}))
    x, t, e = np.array([0.05, 0.2, 0.37, 0.44]), np.array([0.0, 0.13, 0.5, 0.91]), 1e-6
    d = wave.derivatives(x, t)
    assert d.h.shape == (4, 2)
    fd_t = (wave.h(x, t + e) - wave.h(x, t - e)) / (2 * e)
    fd_x = (wave.h(x + e, t) - wave.h(x - e, t)) / (2 * e)
    fd_xt = (wave.derivatives(x, t + e).h_x - wave.derivatives(x, t - e).h_x) / (2 * e)
    for ad, fd in ((d.h_t, fd_t), (d.h_x, fd_x), (d.h_xt, fd_xt)):
        np.testing.assert_allclose(ad, fd, atol=1e-6 * np.abs(fd).max())


def test_3d_expr_and_function_shapes():
    fam = get_family("helical")
    x, t = ca.SX.sym("x"), ca.SX.sym("t")
    h = fam.expr(x, t, ca.SX.sym("p", len(fam.params)), L)
    assert h.shape == (2, 1)
    outs = fam.function()(0.3, 0.1, make_wave("helical", L=L, k=K).p, L)
    assert all(o.shape == (2, 1) for o in outs)
    h_y, h_z = get_family("lh-cubic").expr_yz(x, t, ca.SX.sym("p", 5), L)
    assert h_y.shape == (1, 1) and float(ca.evalf(ca.substitute(h_z, x, 0.2))) == 0.0


def test_3d_validation_names_parameter_value_and_limit():
    with pytest.raises(WaveError) as err:
        make_wave("helical", L=L, k=K, handedness=0.5)
    assert "handedness" in str(err.value) and "0.5" in str(err.value)
    with pytest.raises(WaveError) as err:
        make_wave("helical", L=L, k=K, handedness=0.0)
    assert "handedness" in str(err.value) and "-1" in str(err.value)
    with pytest.raises(WaveError) as err:
        make_wave("lh-cubic+roll", L=L, k=K, roll=4.0)
    assert "roll" in str(err.value) and "3.14159" in str(err.value)
    with pytest.raises(WaveError, match="w2"):
        make_wave("nurbs3d-cubic", L=L, k=K, w2=-1.0)


def test_lighthill_refuses_a_3d_wave():
    with pytest.raises(WaveError, match="planar"):
        lighthill(make_wave("helical", L=L, k=K), U=0.15, span=0.08)


def test_a_3d_user_builder_must_return_two_components():
    with pytest.raises(WaveError, match="pair"):
        register_family("test-bad-3d", lambda x, t, p, L: x * p["a"], ["a"], components=2, replace=True)
    fam = register_family(
        "test-good-3d", lambda x, t, p, L: (x * p["a"], -x * p["a"]), ["a"], {"a": 2.0}, components=2, replace=True
    )
    assert fam.evaluate([0.1, 0.2], 0.0, [2.0], L)[0].tolist() == [[0.2, -0.2], [0.4, -0.4]]
