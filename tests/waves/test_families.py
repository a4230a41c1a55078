"""Built-in families against direct NumPy evaluations of their equations."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from symfish.waves import BUILTIN_FAMILIES, PUBLISHED_C3, PUBLISHED_C12, get_family, make_wave

L = 0.45
K = 2 * math.pi / 0.43  # rad/m
F = 1.1  # Hz
RNG = np.random.default_rng(3)


def quad(x, p):
    return p["c1"] * x + p["c2"] * x**2


def cubic(x, p):
    return quad(x, p) + p["c3"] * x**3


def phase(x, t, p):
    return p.get("k", 0.0) * x + 2 * math.pi * p["f"] * t


def np_sinc(z):
    return np.sinc(z / math.pi)  # numpy's sinc is sin(pi z)/(pi z)


def reg(d, eps):
    return d / (d**2 + eps**2)


# Reference forms in the paper's convention (phase kx + 2πft), written from SPEC §4.
REFERENCE = {
    "oscillating-sine": lambda x, t, p: quad(x, p) * np.sin(2 * math.pi * p["f"] * t),
    "lh-quadratic": lambda x, t, p: quad(x, p) * np.sin(phase(x, t, p)),
    "lh-cubic": lambda x, t, p: cubic(x, p) * np.sin(phase(x, t, p)),
    "nurb-norm-quadratic": lambda x, t, p: quad(x, p) / math.hypot(p["c1"], p["c2"]) * np.sin(phase(x, t, p)),
    "nurb-norm-cubic": lambda x, t, p: (
        cubic(x, p) / math.sqrt(p["c1"] ** 2 + p["c2"] ** 2 + p["c3"] ** 2) * np.sin(phase(x, t, p))
    ),
    "sinc": lambda x, t, p: quad(x, p) * np_sinc(phase(x, t, p)),
    "sinc-literal": lambda x, t, p: quad(x, p) * np.sin(phase(x, t, p)) * reg(2 * math.pi * p["f"] * t, p["eps"]),
    "dirichlet": lambda x, t, p: quad(x, p) * np.sin(p["N"] * phase(x, t, p)) / (p["N"] * np.sin(phase(x, t, p))),
    "dirichlet-literal": lambda x, t, p: (
        quad(x, p) * np.sin(p["N"] * phase(x, t, p)) * reg(p["N"] * np.sin(2 * math.pi * p["f"] * t), p["eps"])
    ),
    "dirichlet-damped": lambda x, t, p: (
        p["a"]
        * np.sin(phase(x, t, p))
        / np.sqrt(quad(x, p) ** 2 + p["eps_x"] ** 2)
        * reg(np.sin(2 * math.pi * p["f"] * t), p["eps_t"])
    ),
    "anguilliform": lambda x, t, p: quad(x, p) * np.exp(p["alpha"] * (x / L - 1)) * np.sin(phase(x, t, p)),
}
ANALYTIC = sorted(REFERENCE)


def wave_for(name, direction="tailward", **extra):
    kw = {} if name == "oscillating-sine" else {"k": K}
    return make_wave(name, L=L, direction=direction, f=F, **kw, **extra)


def sample_points(n=200):
    x = RNG.uniform(0.01, L, n)
    t = RNG.uniform(0.01, 2.0, n)
    return x, t


@pytest.mark.parametrize("name", ANALYTIC)
@pytest.mark.parametrize("c12", PUBLISHED_C12)
def test_paper_direction_matches_equation(name, c12):
    extra = {"c1": c12[0], "c2": c12[1]}
    if "c3" in get_family(name).param_names:
        extra["c3"] = PUBLISHED_C3[1]
    w = wave_for(name, "paper", **extra)
    x, t = sample_points()
    ref = REFERENCE[name](x, t, w.params)
    ok = np.isfinite(ref) & (np.abs(np.sin(phase(x, t, w.params))) > 1e-3)
    np.testing.assert_allclose(w.h(x, t)[ok], ref[ok], rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("name", ANALYTIC)
def test_tailward_is_paper_form_time_reversed(name):
    x, t = sample_points()
    w = wave_for(name)
    sign = 1.0 if name == "oscillating-sine" else -1.0  # the standing wave is not reversed
    ref = REFERENCE[name](x, sign * t, w.params)
    ok = np.abs(np.sin(phase(x, sign * t, w.params))) > 1e-3
    np.testing.assert_allclose(w.h(x, t)[ok], ref[ok], rtol=1e-10, atol=1e-14)


def test_default_phase_is_kx_minus_omega_t():
    w = wave_for("lh-quadratic")
    x, t = sample_points()
    p = w.params
    ref = quad(x, p) * np.sin(p["k"] * x - 2 * math.pi * p["f"] * t)
    np.testing.assert_allclose(w.h(x, t), ref, rtol=1e-12, atol=1e-15)


def test_removable_limits_of_sinc_and_dirichlet():
    x = np.linspace(0.05, L, 7)
    w = wave_for("sinc")
    t_zero = K * x / (2 * math.pi * F)  # tailward phase kx − 2πft = 0
    np.testing.assert_allclose(w.h(x, t_zero), quad(x, w.params), rtol=1e-12)
    for N in (2, 3, 4, 7):
        wd = wave_for("dirichlet", N=N)
        for m in (-2, -1, 0, 1, 3):
            t_m = (K * x - m * math.pi) / (2 * math.pi * F)  # phase = mπ
            expected = (-1.0) ** (m * (N - 1)) * quad(x, wd.params)
            np.testing.assert_allclose(wd.h(x, t_m), expected, rtol=1e-9)


@pytest.mark.parametrize("name", ["sinc-literal", "dirichlet-literal", "dirichlet-damped"])
@pytest.mark.parametrize("direction", ["tailward", "paper"])
def test_regularised_forms_at_their_poles(name, direction):
    """At x = 0, t = 0 and the zeros of sin(2πft): the stated regularisation."""
    w = wave_for(name, direction, **({"a": 0.003} if name == "dirichlet-damped" else {}))
    x = np.array([0.0, 0.0, 0.2, 0.3, L, 0.1, 0.0])
    t = np.array([0.0, 0.5 / F, 0.0, 1.0 / F, 1.5 / F, 1e-3, 0.37])
    sign = 1.0 if direction == "paper" else -1.0
    ref = REFERENCE[name](x, sign * t, w.params)
    np.testing.assert_allclose(w.h(x, t), ref, rtol=1e-10, atol=1e-15)
    poles = {"sinc-literal": [0, 2], "dirichlet-literal": [0, 1, 2, 3, 4]}.get(name, [])
    np.testing.assert_allclose(w.h(x[poles], t[poles]), 0.0, atol=1e-15)  # 0 at the poles


def test_literal_forms_approach_the_paper_far_from_poles():
    x, t = sample_points()
    for name, eps in (("sinc-literal", 1e-6), ("dirichlet-literal", 1e-6)):
        w = wave_for(name, "paper", eps=eps)
        p = w.params
        if name == "sinc-literal":
            paper = quad(x, p) * np.sin(phase(x, t, p)) / (2 * math.pi * F * t)
        else:
            paper = quad(x, p) * np.sin(p["N"] * phase(x, t, p)) / (p["N"] * np.sin(2 * math.pi * F * t))
        ok = np.abs(np.sin(2 * math.pi * F * t)) > 0.1
        np.testing.assert_allclose(w.h(x, t)[ok], paper[ok], rtol=1e-9)


def test_travelling_direction_of_the_crest():
    x = np.linspace(0.0, L, 4501)
    for direction, sign in (("tailward", 1.0), ("paper", -1.0)):
        w = make_wave("lh-quadratic", L=L, c1=0.1, c2=0.0, k=4 * math.pi / L, f=1.0, direction=direction)
        crest = []
        for t in (0.0, 0.02, 0.04):
            h = w.h(x, t) / x.clip(1e-9)  # remove the envelope: the pure carrier
            crest.append(x[np.argmax(np.where((x > 0.15) & (x < 0.33), h, -np.inf))])
        steps = np.diff(crest)
        assert np.all(sign * steps > 0), (direction, crest)
        c = 2 * math.pi * 1.0 / (4 * math.pi / L)  # phase speed ω/k (m/s)
        np.testing.assert_allclose(sign * steps, c * 0.02, atol=2e-4)


@pytest.mark.parametrize("name", BUILTIN_FAMILIES)
def test_symbolic_expression_matches_numeric(name):
    w = wave_for(name)
    fam = get_family(name)
    x, t = ca.MX.sym("x"), ca.MX.sym("t")
    p = ca.MX.sym("p", len(fam.params))
    fn = ca.Function("h", [x, t, p], [fam.expr(x, t, p, L)])
    xs, ts = sample_points(20)
    got = np.array([float(fn(a, b, w.p)) for a, b in zip(xs, ts, strict=True)])
    np.testing.assert_allclose(got, w.h(xs, ts), rtol=1e-12, atol=1e-15)
    sx = ca.SX.sym("x"), ca.SX.sym("t")
    g = ca.Function("g", list(sx), [w.expr(*sx)])
    np.testing.assert_allclose(float(g(xs[0], ts[0])), w.h(xs[0], ts[0]), rtol=1e-12)


def test_scalar_and_shape_handling():
    w = wave_for("lh-cubic")
    assert isinstance(w.h(0.2, 0.1), float)
    assert w.h(np.zeros((3, 1)), np.zeros((1, 5))).shape == (3, 5)
    assert w.h(np.zeros(0), 0.0).shape == (0,)
    big = np.linspace(0, L, 5000)
    np.testing.assert_allclose(w.h(big, 0.3), w.spec.evaluate(big, 0.3, w.p, L)[0])
