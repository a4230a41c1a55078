"""The unrolled LDLᵀ solves of :mod:`symfish.swim.ldl` against NumPy, and what each divides by."""

from __future__ import annotations

import casadi as ca
import numpy as np

from symfish.swim.ldl import ldl_factor, ldl_solve, ldl_solve_reciprocals, reciprocals


def _spd(n: int, seed: int) -> np.ndarray:
    a = np.random.default_rng(seed).normal(size=(n, n))
    return a @ a.T + n * np.eye(n)


def _divisions(fn: ca.Function) -> int:
    return sum(fn.instruction_id(k) == ca.OP_DIV for k in range(fn.n_instructions()))


def test_the_solve_from_the_diagonals_reciprocals_is_numpys_and_divides_by_nothing():
    n = 6
    A, b = ca.SX.sym("A", n, n), ca.SX.sym("b", n)
    Lm, d = ldl_factor(A)
    L = ca.vertcat(*[Lm[i][j] for i in range(n) for j in range(i)])
    factors = ca.Function("factors", [A], [L, ca.vertcat(*d), ca.vertcat(*reciprocals(d))])
    Ls, rs = ca.SX.sym("L", L.numel()), ca.SX.sym("r", n)
    Lrows = [[None] * n for _ in range(n)]
    k = 0
    for i in range(n):
        for j in range(i):
            Lrows[i][j], k = Ls[k], k + 1
    solve = ca.Function("solve", [Ls, rs, b], [ldl_solve_reciprocals(Lrows, [rs[i] for i in range(n)], b)])
    dividing = ca.Function("dividing", [A, b], [ldl_solve(Lm, d, b)])
    assert _divisions(solve) == 0 and _divisions(dividing) >= n
    for seed in range(5):
        M, rhs = _spd(n, seed), np.random.default_rng(10 + seed).normal(size=n)
        Lv, dv, rv = (np.asarray(v).ravel() for v in factors(M))
        np.testing.assert_allclose(rv, 1 / dv, rtol=1e-15)
        x = np.asarray(solve(Lv, rv, rhs)).ravel()
        np.testing.assert_allclose(x, np.linalg.solve(M, rhs), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(x, np.asarray(dividing(M, rhs)).ravel(), rtol=1e-14, atol=1e-15)
