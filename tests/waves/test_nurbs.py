"""NURBS envelope (eq 9) against geomdl, SciPy homogeneous splines and a hand-checked Bézier."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from geomdl import NURBS
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from symfish.infra.errors import WaveError
from symfish.waves import make_wave, nurbs_envelope, register_nurbs_family
from symfish.waves.nurbs import clamped_uniform_knots

U = np.linspace(0.0, 1.0, 101)


def envelope_function(n, degree):
    """A(u) and dA/du as a CasADi Function of (u, P, w)."""
    u, P, w = ca.SX.sym("u"), ca.SX.sym("P", n), ca.SX.sym("w", n)
    A = nurbs_envelope(u, [P[i] for i in range(n)], [w[i] for i in range(n)], degree)
    return ca.Function("A", [u, P, w], [A, ca.gradient(A, u)])


def geomdl_curve(P, w, degree):
    crv = NURBS.Curve()
    crv.degree = degree
    crv.ctrlpts = [[float(i), float(p)] for i, p in enumerate(P)]
    crv.weights = [float(v) for v in w]
    crv.knotvector = list(clamped_uniform_knots(len(P), degree))
    return crv


CASES = [(2, 3), (2, 4), (2, 6), (3, 4), (3, 5), (3, 7)]


@pytest.mark.parametrize(("degree", "n"), CASES)
def test_matches_geomdl_values_and_derivatives(degree, n):
    rng = np.random.default_rng(degree * 10 + n)
    P, w = rng.uniform(-0.05, 0.1, n), rng.uniform(0.2, 5.0, n)
    fn = envelope_function(n, degree)
    crv = geomdl_curve(P, w, degree)
    for u in U:
        A, dA = (float(v) for v in fn(u, P, w))
        ders = crv.derivatives(float(u), order=1)
        assert A == pytest.approx(ders[0][1], rel=1e-12, abs=1e-14)
        assert dA == pytest.approx(ders[1][1], rel=1e-9, abs=1e-12)


@pytest.mark.parametrize(("degree", "n"), CASES)
def test_matches_scipy_homogeneous_coordinates(degree, n):
    rng = np.random.default_rng(n)
    P, w = rng.uniform(-0.05, 0.1, n), rng.uniform(0.2, 5.0, n)
    knots = clamped_uniform_knots(n, degree)
    ref = BSpline(knots, w * P, degree)(U) / BSpline(knots, w, degree)(U)
    fn = envelope_function(n, degree)
    got = np.array([float(fn(u, P, w)[0]) for u in U])
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)


def test_hand_checked_rational_bezier():
    # Degree-2 Bézier (knots 0,0,0,1,1,1): N = (1-u)², 2u(1-u), u².
    # At u = 0.5: N = (0.25, 0.5, 0.25); num = 0.0025 + 0.075 + 0.005 = 0.0825,
    # den = 0.25 + 1.5 + 0.25 = 2, so A = 0.04125 m.
    P, w = [0.01, 0.05, 0.02], [1.0, 3.0, 1.0]
    fn = envelope_function(3, 2)
    assert float(fn(0.5, P, w)[0]) == pytest.approx(0.04125, rel=1e-14)
    assert float(fn(0.0, P, w)[0]) == pytest.approx(0.01, rel=1e-14)  # interpolates the ends
    assert float(fn(1.0, P, w)[0]) == pytest.approx(0.02, rel=1e-14)
    # At u = 0.25: N = (0.5625, 0.375, 0.0625): num = 0.005625 + 0.05625 + 0.00125,
    # den = 0.5625 + 1.125 + 0.0625 = 1.75.
    assert float(fn(0.25, P, w)[0]) == pytest.approx(0.063125 / 1.75, rel=1e-14)


@settings(max_examples=30, deadline=None)
@given(scale=st.floats(0.01, 100.0), u=st.floats(0.0, 1.0))
def test_weights_are_projective(scale, u):
    P, w = np.array([0.0, 0.03, -0.01, 0.04]), np.array([1.0, 2.0, 0.5, 1.5])
    fn = envelope_function(4, 2)
    assert float(fn(u, P, scale * w)[0]) == pytest.approx(float(fn(u, P, w)[0]), abs=1e-14)


def test_wave_is_envelope_times_travelling_sine():
    L, k, f = 0.45, 14.0, 1.1
    wave = make_wave("nurbs-cubic", L=L, k=k, f=f, w2=4.0)
    P = [wave.params[f"P{i}"] for i in range(5)]
    w = [wave.params[f"w{i}"] for i in range(5)]
    crv = geomdl_curve(P, w, 3)
    x = np.linspace(0.0, L, 37)
    t = 0.3
    env = np.array([crv.evaluate_single(float(v))[1] for v in x / L])
    np.testing.assert_allclose(wave.h(x, t), env * np.sin(k * x - 2 * math.pi * f * t), rtol=1e-11, atol=1e-15)


def test_default_envelope_is_close_to_videler_hess():
    wave = make_wave("nurbs-quadratic", L=0.45, k=14.0, f=1.0)
    fam = wave.spec
    u = ca.SX.sym("u")
    A = ca.Function("A", [u], [nurbs_envelope(u, [wave.params[f"P{i}"] for i in range(4)], [1.0] * 4, 2)])
    assert fam.defaults["P3"] == pytest.approx(0.045)  # tail amplitude 0.1 L
    vh = 0.45 * (0.02 - 0.08 * U + 0.16 * U**2)
    np.testing.assert_allclose([float(A(v)) for v in U], vh, rtol=1e-6, atol=1e-9)


def test_clamped_outside_the_body_and_symbolic_mx():
    P, w = [0.01, 0.02, 0.05], [1.0, 2.0, 1.0]
    fn = envelope_function(3, 2)
    assert float(fn(-0.3, P, w)[0]) == pytest.approx(0.01)
    assert float(fn(1.7, P, w)[0]) == pytest.approx(0.05)
    u, Pm = ca.MX.sym("u"), ca.MX.sym("P", 3)
    g = ca.Function("g", [u, Pm], [nurbs_envelope(u, [Pm[0], Pm[1], Pm[2]], w, 2)])
    assert float(g(0.4, P)) == pytest.approx(float(fn(0.4, P, w)[0]), rel=1e-14)


def test_custom_family_and_invalid_inputs():
    fam = register_nurbs_family("test-nurbs-6", degree=3, n_points=6, replace=True)
    assert fam.param_names[:2] == ("P0", "P1") and "w5" in fam.param_names
    make_wave("test-nurbs-6", L=0.3, k=10.0).h(0.1, 0.0)
    with pytest.raises(WaveError, match="n_points"):
        register_nurbs_family("bad", degree=3, n_points=3)
    with pytest.raises(WaveError, match="w1"):
        make_wave("nurbs-quadratic", L=0.45, k=10.0, w1=0.0)
    with pytest.raises(WaveError, match="weights"):
        nurbs_envelope(0.5, [0.0, 1.0, 2.0], [1.0, 1.0], 2)
