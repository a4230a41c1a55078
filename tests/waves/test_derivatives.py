"""AD derivatives against finite differences; no NaN/inf anywhere, singular points included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.waves import BUILTIN_FAMILIES, PUBLISHED_C3, PUBLISHED_C12, get_family, make_wave

L = 0.45
K = 2 * math.pi / 0.43
F = 1.1
STEP = 1e-6  # central-difference step in x (m) and t (s)
FD_RTOL = 1e-5  # relative to the largest magnitude of the checked derivative


def wave_for(name, direction="tailward", **extra):
    kw = {} if name == "oscillating-sine" else {"k": K}
    return make_wave(name, L=L, direction=direction, f=F, **{**kw, **extra})


def coefficient_sets(name):
    """Both published (c1, c2) sets, with both c3 values where the family has c3."""
    names = get_family(name).param_names
    if "c1" not in names:  # NURBS: defaults and an uneven-weight envelope
        yield {}
        yield {"w1": 4.0, "w2": 0.2, "P0": -0.01, "P3": 0.06}
        return
    has_c3 = "c3" in names
    for c1, c2 in PUBLISHED_C12:
        for c3 in PUBLISHED_C3 if has_c3 else (None,):
            yield {"c1": c1, "c2": c2, **({"c3": c3} if has_c3 else {})}


def singular_points():
    """Dense (x, t) grid with x = 0, t = 0, the zeros of sin(2πft) and phase = mπ."""
    x = np.linspace(0.0, L, 46)
    t = np.union1d(np.linspace(-1 / F, 2 / F, 91), np.arange(-2, 5) / (2 * F))
    X, T = np.meshgrid(x, t)
    m = np.arange(-4, 4)[:, None]
    for sign in (1.0, -1.0):  # phase k x ∓ 2πft = mπ in either direction
        tm = sign * (K * x[None, :] - m * math.pi) / (2 * math.pi * F)
        X = np.concatenate([X.ravel(), np.broadcast_to(x, tm.shape).ravel()])
        T = np.concatenate([T.ravel(), tm.ravel()])
    return X, T


def assert_close(got, ref, what):
    scale = max(float(np.max(np.abs(ref))), 1e-12)
    np.testing.assert_allclose(got, ref, rtol=FD_RTOL, atol=FD_RTOL * scale, err_msg=what)


@pytest.mark.parametrize("name", BUILTIN_FAMILIES)
def test_ad_derivatives_match_finite_differences(name):
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.uniform(0.0, L, 40), [0.0, 0.0, L]])
    t = np.concatenate([rng.uniform(-1.0, 2.0, 40), [0.0, 1 / (2 * F), 0.0]])
    if name.startswith("nurbs"):  # envelope clamped outside [0, L]: kinks at the ends
        x = np.clip(x, 2 * STEP, L - 2 * STEP)
    for params in coefficient_sets(name):
        w = wave_for(name, **params)
        d = w.derivatives(x, t)
        dxp, dxm = w.derivatives(x + STEP, t), w.derivatives(x - STEP, t)
        dtp, dtm = w.derivatives(x, t + STEP), w.derivatives(x, t - STEP)
        assert_close(d.h_t, (dtp.h - dtm.h) / (2 * STEP), f"{name} h_t")
        assert_close(d.h_x, (dxp.h - dxm.h) / (2 * STEP), f"{name} h_x")
        assert_close(d.h_tt, (dtp.h_t - dtm.h_t) / (2 * STEP), f"{name} h_tt")
        assert_close(d.h_xt, (dtp.h_x - dtm.h_x) / (2 * STEP), f"{name} h_xt")
        assert_close(d.h_xx, (dxp.h_x - dxm.h_x) / (2 * STEP), f"{name} h_xx")


@pytest.mark.parametrize("name", ["nurbs-quadratic", "nurbs-cubic"])
def test_nurbs_end_derivatives_are_one_sided_from_inside(name):
    w = wave_for(name, w1=3.0, P0=0.02)
    t = np.array([0.1, 0.4, 0.7])
    for x0, s in ((0.0, 1.0), (L, -1.0)):  # forward difference at the nose, backward at the tail
        f0, f1, f2 = (w.h(x0 + s * j * STEP, t) for j in range(3))
        one_sided = s * (-3 * f0 + 4 * f1 - f2) / (2 * STEP)
        np.testing.assert_allclose(w.derivatives(x0, t).h_x, one_sided, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("direction", ["tailward", "paper"])
@pytest.mark.parametrize("name", BUILTIN_FAMILIES)
def test_all_finite_on_dense_grid_with_singular_points(name, direction):
    X, T = singular_points()
    for params in coefficient_sets(name):
        d = wave_for(name, direction, **params).derivatives(X, T)
        for field in ("h", "h_t", "h_x", "h_tt", "h_xt", "h_xx"):
            assert np.isfinite(getattr(d, field)).all(), (name, params, field)


REAL = st.floats(-1.0, 1.0, allow_nan=False)
POS = st.floats(0.0, 1.0, allow_nan=False)


def random_params(name):
    """A strategy of valid parameter dicts for the family."""
    fam = get_family(name)
    out = {}
    for spec in fam.params:
        n = spec.name
        if n in ("c1", "c2", "c3", "alpha"):
            out[n] = POS if spec.lo == 0.0 else REAL
        elif n == "k":
            out[n] = st.floats(0.0, 60.0)
        elif n == "f":
            out[n] = st.floats(0.05, 5.0)
        elif n == "N":
            out[n] = st.integers(1, 12)
        elif n.startswith("eps"):
            out[n] = st.floats(1e-4, 1.0)
        elif n.startswith("w"):
            out[n] = st.floats(0.05, 20.0)
        else:  # NURBS control values (m)
            out[n] = st.floats(-0.1, 0.1)
    return st.fixed_dictionaries(out).filter(lambda p: fam.check is None or not fam.check(p))


@pytest.mark.parametrize("name", BUILTIN_FAMILIES)
def test_finite_for_random_valid_parameters(name):
    @settings(max_examples=25, deadline=None)
    @given(params=random_params(name), t=st.floats(-5.0, 5.0), x=st.floats(0.0, L))
    def check(params, t, x):
        w = make_wave(name, L=L, **params)
        xs = np.array([x, 0.0, L, x])
        ts = np.array([t, t, 0.0, 0.5 / w.params["f"]])
        d = w.derivatives(xs, ts)
        assert all(np.isfinite(getattr(d, f)).all() for f in ("h", "h_t", "h_x", "h_tt"))

    check()
