"""Unrolled LDLᵀ factorisation and solve of small symmetric positive-definite SX matrices.

The swims' mass-matrix solves (:mod:`symfish.swim.equations`, :mod:`symfish.swim.level_frame`): no pivoting is
needed, since D (the mass matrix with added mass) is SPD at every
configuration, and unrolled in SX the factorisation is ~n³/6 operations. With
``reciprocal=True`` the diagonal enters through its reciprocals, n divisions in all
(factor and solve share them; a division's latency is several multiplications'):
the same values to rounding (``x·(1/d)`` for ``x/d``), which the swims in the model's
own water take (:mod:`symfish.swim.equations`); the default keeps the divisions, so
the planar optimiser's and the identification's arithmetic is as it was. A factorisation computed
elsewhere can hand on its reciprocals instead of its diagonal (:func:`reciprocals`,
:func:`ldl_solve_reciprocals`: no division in the solve), as a prescribed 6-DOF swim's joint
terms do (:mod:`symfish.swim.level_frame`), the optimiser's 6-DOF problems included.
"""

from __future__ import annotations

import casadi as ca

__all__ = [
    "ldl_factor",
    "ldl_solve",
    "ldl_solve_reciprocals",
    "exact_reciprocal",
    "reciprocals",
    "spd_solve",
    "spd_solve_rows",
]


def ldl_factor(A: ca.SX, reciprocal: bool = False) -> tuple[list[list], list]:
    """Unrolled LDLᵀ of a symmetric positive-definite A: (unit lower L by rows, diagonal d)."""
    Lm, d, _r = _factor(A, reciprocal)
    return Lm, d


def _factor(A: ca.SX, reciprocal: bool) -> tuple[list[list], list, list | None]:
    """:func:`ldl_factor`'s (L, d) and, with ``reciprocal``, the diagonal's reciprocals it divided by."""
    n = A.shape[0]
    Lm: list[list] = [[None] * n for _ in range(n)]
    d: list = [None] * n
    r: list | None = [None] * n if reciprocal else None
    for j in range(n):
        d[j] = A[j, j] - sum((Lm[j][k] ** 2 * d[k] for k in range(j)), ca.SX(0))
        if r is not None:
            r[j] = exact_reciprocal(d[j])  # one division per column
        for i in range(j + 1, n):
            acc = sum((Lm[i][k] * Lm[j][k] * d[k] for k in range(j)), ca.SX(0))
            Lm[i][j] = (A[i, j] - acc) * r[j] if r is not None else (A[i, j] - acc) / d[j]
    return Lm, d, r


def ldl_solve(Lm: list[list], d: list, b: ca.SX, reciprocal: bool = False) -> ca.SX:
    """``A⁻¹ b`` from :func:`ldl_factor`'s factors (forward, diagonal, backward)."""
    return _solve(Lm, d, reciprocals(d) if reciprocal else None, b)


def reciprocals(d: list) -> list:
    """The reciprocals ``1/d_i`` of :func:`ldl_factor`'s diagonal, each one division (for
    :func:`ldl_solve_reciprocals`)."""
    return [exact_reciprocal(v) for v in d]


def ldl_solve_reciprocals(Lm: list[list], r: list, b: ca.SX) -> ca.SX:
    """:func:`ldl_solve` with ``reciprocal``, from L and the diagonal's reciprocals ``r``
    (:func:`reciprocals`) computed elsewhere: no division (a prescribed 6-DOF swim takes them
    with its joints' other terms, once per time point)."""
    return _solve(Lm, r, r, b)


def _solve(Lm: list[list], d: list, r: list | None, b: ca.SX) -> ca.SX:
    """:func:`ldl_solve` with the diagonal's reciprocals ``r`` given (None: divide by ``d``)."""
    n = len(d)
    z: list = [None] * n
    for i in range(n):
        z[i] = b[i] - sum((Lm[i][k] * z[k] for k in range(i)), ca.SX(0))
    x: list = [None] * n
    for i in reversed(range(n)):
        zd = z[i] * r[i] if r is not None else z[i] / d[i]
        x[i] = zd - sum((Lm[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))
    return ca.vertcat(*x)


def exact_reciprocal(v: ca.SX) -> ca.SX:
    """``1/v`` exactly (``2/v`` is ``2·fl(1/v)``, halving is exact), in a form CasADi does not fold
    back into a division when multiplied (``x·(1/v)`` it simplifies to ``x/v``)."""
    return 0.5 * (2 / v)


def spd_solve(A: ca.SX, b: ca.SX, reciprocal: bool = False) -> ca.SX:
    """``A⁻¹ b`` for a symmetric positive-definite A by an unrolled LDLᵀ (no pivoting needed).

    ~n³/6 + n² operations instead of the ~2n³ of a symbolic QR; D (the mass
    matrix with added mass) is SPD at every configuration.
    """
    return _solve(*_factor(A, reciprocal), b)  # the solve takes the factor's reciprocals


def spd_solve_rows(A: ca.SX, b: ca.SX) -> ca.SX:
    """``A⁻¹ b`` for a symmetric positive-definite A, as :func:`spd_solve` with ``reciprocal``, but
    factorised by rows (Crout): row i's unscaled entries ``t_ij = A_ij − Σ_k t_ik L_jk`` (k < j)
    give ``L_ij = t_ij / d_j`` and ``d_i = A_ii − Σ_j t_ij L_ij``, so each term of the sums is one
    product, not ``L_ik L_jk d_k``'s two. The same solution to rounding."""
    n = A.shape[0]
    Lm: list[list] = [[None] * n for _ in range(n)]
    d: list = [None] * n
    r: list = [None] * n
    for i in range(n):
        t = [None] * i
        for j in range(i):
            t[j] = A[i, j] - sum((t[k] * Lm[j][k] for k in range(j)), ca.SX(0))
            Lm[i][j] = t[j] * r[j]
        d[i] = A[i, i] - sum((t[j] * Lm[i][j] for j in range(i)), ca.SX(0))
        r[i] = exact_reciprocal(d[i])
    return _solve(Lm, d, r, b)
