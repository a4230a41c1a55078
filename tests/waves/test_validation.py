"""Parameter validation, registry behaviour and user-defined families."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from symfish.infra.errors import WaveError
from symfish.waves import (
    BUILTIN_FAMILIES,
    Wave,
    families,
    get_family,
    make_wave,
    register_family,
    register_sympy_family,
)

L = 0.45


@pytest.mark.parametrize(
    ("name", "params", "bad"),
    [
        ("lh-cubic", {"k": 10.0, "f": 0.0}, "f"),
        ("lh-cubic", {"k": 10.0, "f": -1.0}, "f"),
        ("lh-cubic", {"k": 10.0, "f": math.nan}, "f"),
        ("lh-cubic", {"k": 10.0, "f": math.inf}, "f"),
        ("lh-cubic", {"k": -1.0}, "k"),
        ("lh-cubic", {"k": 10.0, "c3": "0.1"}, "c3"),
        ("lh-cubic", {"k": 10.0, "c1": True}, "c1"),
        ("lh-cubic", {"k": 10.0, "lambda": 0.4}, "lambda"),
        ("lh-cubic", {}, "k"),
        ("dirichlet", {"k": 10.0, "N": 2.5}, "N"),
        ("dirichlet", {"k": 10.0, "N": 0}, "N"),
        ("sinc-literal", {"k": 10.0, "eps": 0.0}, "eps"),
        ("dirichlet-damped", {"k": 10.0, "c1": -0.1}, "c1"),
        ("nurb-norm-quadratic", {"k": 10.0, "c1": 0.0, "c2": 0.0}, "c1,c2"),
        ("nurbs-cubic", {"k": 10.0, "w3": -1.0}, "w3"),
    ],
)
def test_bad_parameters_name_family_parameter_and_range(name, params, bad):
    with pytest.raises(WaveError) as info:
        make_wave(name, L=L, **params)
    fields = [p.field for p in info.value.problems]
    assert f"wave {name!r}: {bad}" in fields, str(info.value)
    assert name in str(info.value)
    if bad == "f":
        assert "> 0 (Hz)" in str(info.value)


def test_all_problems_reported_at_once_and_body_length_checked():
    with pytest.raises(WaveError) as info:
        make_wave("lh-quadratic", L=-1.0, f=0.0, k=-2.0, foo=1.0)
    fields = {p.field.split(": ")[1] for p in info.value.problems}
    assert fields == {"L", "f", "k", "foo"}


def test_unknown_family_and_direction():
    with pytest.raises(WaveError, match="lh-cubic"):  # lists the known families
        get_family("lh-cubc")
    with pytest.raises(WaveError, match="direction"):
        make_wave("lh-cubic", L=L, k=1.0, direction="headward")
    with pytest.raises(WaveError, match="finite"):
        make_wave("lh-cubic", L=L, k=1.0).h(np.nan, 0.0)


def test_registry_lists_builtins_and_refuses_silent_replacement():
    assert set(BUILTIN_FAMILIES) <= set(families())
    assert len(BUILTIN_FAMILIES) == 13
    with pytest.raises(WaveError, match="already registered"):
        register_family("lh-cubic", lambda x, t, p, L: x, [])
    with pytest.raises(WaveError, match="builder failed"):
        register_family("test-broken", lambda x, t, p, L: p["missing"], ["a"])
    with pytest.raises(WaveError, match="unique"):
        register_family("test-dup", lambda x, t, p, L: x, ["a", "a"])


def test_wave_is_frozen_and_fills_defaults():
    w = make_wave("lh-cubic", L=L, k=12.0)
    assert w.params == {"c1": 0.002, "c2": 0.00835, "c3": 0.01, "k": 12.0, "f": 1.1}
    assert w.period == pytest.approx(1 / 1.1)
    with pytest.raises(AttributeError):
        w.L = 1.0  # type: ignore[misc]
    w2 = w.replace(f=2.0)
    assert w2.params["f"] == 2.0 and w.params["f"] == 1.1
    assert isinstance(hash(w), int)
    assert Wave("lh-cubic", {"k": 12.0}, L) == w


def travelling(x, t, p, L):
    return p["a"] * ca.sin(p["k"] * x - 2 * math.pi * p["f"] * t)


def test_user_family_from_callable():
    register_family("test-callable", travelling, ["a", "k", "f"], {"a": 0.01}, replace=True)
    w = make_wave("test-callable", L=L, k=10.0, f=1.0)
    x, t = np.linspace(0, L, 11), 0.3
    np.testing.assert_allclose(w.h(x, t), 0.01 * np.sin(10 * x - 2 * math.pi * t), rtol=1e-13)
    d = w.derivatives(x, t)
    np.testing.assert_allclose(d.h_t, -0.01 * 2 * math.pi * np.cos(10 * x - 2 * math.pi * t))
    # tailward convention as written; "paper" flips the time
    wp = make_wave("test-callable", L=L, k=10.0, f=1.0, direction="paper")
    np.testing.assert_allclose(wp.h(x, t), 0.01 * np.sin(10 * x + 2 * math.pi * t), rtol=1e-13)


def test_user_family_from_sympy():
    x, t, L_, a, k, f = sp.symbols("x t L a k f")
    expr = a * (x / L_) ** 2 * sp.sin(k * x - 2 * sp.pi * f * t) + sp.sqrt(a**2) * 0
    register_sympy_family("test-sympy", expr, ["a", "k", "f"], {"a": 0.02}, replace=True)
    w = make_wave("test-sympy", L=L, k=8.0, f=1.5)
    xs, ts = np.linspace(0, L, 9), np.linspace(0, 1, 9)
    ref = 0.02 * (xs / L) ** 2 * np.sin(8 * xs - 3 * math.pi * ts)
    np.testing.assert_allclose(w.h(xs, ts), ref, rtol=1e-13, atol=1e-16)
    # exact derivative from the SymPy side agrees with CasADi AD
    dt = sp.lambdify((x, t, L_, a, k, f), sp.diff(expr, t))(xs, ts, L, 0.02, 8.0, 1.5)
    np.testing.assert_allclose(w.derivatives(xs, ts).h_t, dt, rtol=1e-12, atol=1e-15)
    register_sympy_family("test-sympy-str", "a*exp(-x/L)*cos(k*x - 2*pi*f*t)", ["a", "k", "f"], replace=True)
    w2 = make_wave("test-sympy-str", L=L, a=0.01, k=3.0, f=1.0)
    ref = 0.01 * math.exp(-0.2 / L) * math.cos(0.6 - 0.2 * math.pi)
    assert w2.h(0.2, 0.1) == pytest.approx(ref)


def test_sympy_family_errors():
    with pytest.raises(WaveError, match="unknown symbols"):
        register_sympy_family("test-bad", "a*sin(q*x)", ["a"])
    with pytest.raises(WaveError, match="CasADi translation"):
        register_sympy_family("test-bad2", "a*besselj(0, x)", ["a"])


def test_user_family_nonfinite_output_is_refused():
    register_family("test-pole", lambda x, t, p, L: p["a"] / x, ["a"], {"a": 1.0}, replace=True)
    with pytest.raises(WaveError, match="non-finite"):
        make_wave("test-pole", L=L).h(np.array([0.1, 0.0]), 0.0)


def test_family_level_inputs_are_checked():
    fam = get_family("lh-quadratic")
    with pytest.raises(WaveError, match="wrong size"):
        fam.expr(ca.SX.sym("x"), ca.SX.sym("t"), ca.SX.sym("p", 3), L)
    with pytest.raises(WaveError, match="missing"):
        fam.expr(0.1, 0.2, {"c1": 1.0}, L)
    with pytest.raises(WaveError, match="parameter vector"):
        fam.evaluate([0.1], [0.2], [1.0, 2.0], L)


def test_package_usage_example_runs():
    import textwrap

    import symfish.waves as waves

    code = textwrap.dedent(waves.__doc__.split("Example::")[1].strip("\n"))
    scope: dict = {}
    exec(code, scope)  # the example in the package docstring must stay true
    assert scope["res"].thrust > 0 and scope["h"].shape == (3,)
