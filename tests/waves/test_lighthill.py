"""Lighthill quantities (SPEC §3) against closed forms for a pure travelling wave."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.infra.errors import WaveError
from symfish.waves import (
    added_mass_per_length,
    build_lighthill_function,
    lateral_velocity,
    lighthill,
    make_wave,
    register_family,
)

L = 0.45


def pure(x, t, p, L):
    """h = a sin(kx − 2πft), constant amplitude (m)."""
    return p["a"] * ca.sin(p["k"] * x - 2 * math.pi * p["f"] * t)


register_family(
    "test-pure-travelling",
    pure,
    ["a", "k", "f"],
    {"a": 0.02},
    replace=True,
    roles={"frequency": "f", "wave_number": "k"},
    study=False,
)


@settings(max_examples=40, deadline=None)
@given(k=st.floats(2.0, 40.0), f=st.floats(0.2, 4.0), ratio=st.floats(0.0, 0.95), t0=st.floats(-3.0, 3.0))
def test_pure_travelling_wave_efficiency_is_half_one_plus_u_over_c(k, f, ratio, t0):
    w = make_wave("test-pure-travelling", L=L, k=k, f=f)
    c = 2 * math.pi * f / k  # wave speed (m/s)
    res = lighthill(w, U=ratio * c, span=0.08, t0=t0, n=64)
    assert res.froude_efficiency == pytest.approx((1 + ratio) / 2, abs=1e-6)


def test_pure_travelling_wave_thrust_power_closed_forms():
    a, k, f, U, s = 0.02, 14.0, 1.1, 0.2, 0.08
    w = make_wave("test-pure-travelling", L=L, a=a, k=k, f=f)
    omega = 2 * math.pi * f
    m = 0.25 * math.pi * 1000.0 * s**2
    res = lighthill(w, U=U, span=s)
    assert res.added_mass == pytest.approx(m)
    assert res.thrust == pytest.approx(0.25 * m * a**2 * (omega**2 - U**2 * k**2), rel=1e-10)
    assert res.power == pytest.approx(0.5 * m * U * a**2 * omega * (omega - U * k), rel=1e-10)
    assert res.wake_power == pytest.approx(0.25 * m * U * a**2 * (omega - U * k) ** 2, rel=1e-10)
    assert res.thrust * U == pytest.approx(res.power - res.wake_power, rel=1e-10)


@pytest.mark.parametrize("name", ["lh-quadratic", "lh-cubic", "anguilliform", "nurbs-cubic"])
def test_energy_balance_and_velocity_for_paper_families(name):
    w = make_wave(name, L=L, k=2 * math.pi / 0.43)
    res = lighthill(w, U=0.15, span=0.08, rho=1025.0, Cm=0.9)
    assert res.thrust * res.U == pytest.approx(res.power - res.wake_power, rel=1e-9)
    assert res.froude_efficiency == pytest.approx(res.thrust * res.U / res.power, rel=1e-9)
    assert 0.0 < res.froude_efficiency < 1.0
    t = np.linspace(0, 1, 7)
    d = w.derivatives(L, t)
    np.testing.assert_allclose(lateral_velocity(w, L, t, 0.15), d.h_t + 0.15 * d.h_x)


def test_symbolic_function_matches_numeric():
    w = make_wave("lh-cubic", L=L, k=14.0, c3=0.346)
    F = build_lighthill_function(w.spec, n=64)
    m = added_mass_per_length(0.08)
    eta, thrust, power, _, _ = (float(v) for v in F(w.p, L, 0.15, m))
    res = lighthill(w, U=0.15, span=0.08, n=64)
    assert eta == pytest.approx(res.froude_efficiency, rel=1e-12)
    assert thrust == pytest.approx(res.thrust, rel=1e-12)
    assert power == pytest.approx(res.power, rel=1e-12)
    # differentiable in the wave parameters (what the optimiser needs)
    p = ca.MX.sym("p", len(w.p))
    g = ca.Function("g", [p], [ca.gradient(F(p, L, 0.15, m)[0], p)])
    assert np.isfinite(np.asarray(g(w.p))).all()


def test_invalid_inputs():
    w = make_wave("lh-cubic", L=L, k=14.0)
    with pytest.raises(WaveError, match="span"):
        lighthill(w, U=0.1, span=0.0)
    with pytest.raises(WaveError, match="U"):
        lighthill(w, U=math.nan, span=0.1)
    with pytest.raises(WaveError, match="n"):
        lighthill(w, U=0.1, span=0.1, n=2)
    pw = make_wave("test-pure-travelling", L=L, k=10.0, f=1.0)
    with pytest.raises(WaveError, match="undefined"):  # U = c: the tail does no work
        lighthill(pw, U=2 * math.pi / 10.0, span=0.1)
