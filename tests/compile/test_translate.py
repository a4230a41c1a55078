"""The SymPy/SymEngine → CasADi translator."""

import math

import casadi as ca
import numpy as np
import pytest
import symengine as se
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.compile.translate import to_casadi
from symfish.infra.errors import DerivationError


def _eval(expr_sx, x_sx, value):
    return float(ca.Function("f", [x_sx], [expr_sx])(value))


@pytest.mark.parametrize("lib", [sp, se])
def test_functions_and_powers_match_numeric_evaluation(lib):
    a = lib.Symbol("a")
    exprs = [
        lib.sin(a) ** 2 + lib.cos(a) ** 3,
        lib.sqrt(a) / (1 + a),
        lib.exp(-a) * lib.atan(a),
        a ** lib.Rational(3, 2),
        lib.Abs(a - 2) + lib.pi,
        a**-2,
        lib.tanh(a) * lib.log(a),
    ]
    x = ca.SX.sym("x")
    out = to_casadi(exprs, {"a": x})
    for e, sx in zip(exprs, out, strict=True):
        expected = float(e.subs(a, 0.7))
        assert _eval(sx, x, 0.7) == pytest.approx(expected, rel=1e-14)


def test_cse_and_memo_share_subexpressions():
    """A repeated subexpression is translated once (CSE, and the translator's memo)."""
    a, b = se.symbols("a b")
    big = (se.sin(a) * se.cos(b) + a * b) ** 2
    exprs = [big + 1, big * 2, se.sin(big)]
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    with_cse = ca.Function("f", [x, y], to_casadi(exprs, {"a": x, "b": y}))
    without = ca.Function("g", [x, y], to_casadi(exprs, {"a": x, "b": y}, cse=False))
    assert with_cse.n_instructions() <= without.n_instructions() <= 16
    naive = ca.Function(
        "h",
        [x, y],
        [
            (ca.sin(x) * ca.cos(y) + x * y) ** 2 + 1,
            2 * (ca.sin(x) * ca.cos(y) + x * y) ** 2,
            ca.sin((ca.sin(x) * ca.cos(y) + x * y) ** 2),
        ],
    )
    assert with_cse.n_instructions() < naive.n_instructions()
    np.testing.assert_allclose(np.array(with_cse(0.3, 0.4)).ravel(), np.array(without(0.3, 0.4)).ravel())


def test_numbers_and_constants_fold():
    a = se.Symbol("a")
    (out,) = to_casadi([se.Integer(3) * a + se.pi], {"a": 2.0})
    assert float(out) == pytest.approx(6 + math.pi)


def test_unknown_symbol_is_a_clear_error():
    with pytest.raises(DerivationError, match="'b' has no CasADi value"):
        to_casadi([se.Symbol("b") + 1], {"a": ca.SX.sym("x")})


def test_unknown_function_is_a_clear_error():
    a = sp.Symbol("a")
    with pytest.raises(DerivationError, match="cannot translate"):
        to_casadi([sp.gamma(a)], {"a": ca.SX.sym("x")})


@settings(max_examples=40, deadline=None)
@given(st.floats(0.1, 3.0), st.floats(-2.0, 2.0))
def test_random_polynomial_trig_expressions(u, v):
    a, b = sp.symbols("a b")
    e = (a**3 - 2 * a * b + sp.sin(a * b)) / (1 + b**2) + sp.cos(a) ** 2 * sp.sqrt(a)
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    f = ca.Function("f", [x, y], to_casadi([e], {"a": x, "b": y}))
    assert float(f(u, v)) == pytest.approx(float(e.subs({a: u, b: v})), rel=1e-12, abs=1e-12)
