"""Unrolled LDLᵀ factorisation and solve of small symmetric positive-definite SX matrices.

The swims' mass-matrix solves (:mod:`symfish.swim.equations`, :mod:`symfish.swim.level_frame`): no pivoting is
needed, since D (the mass matrix with added mass) is SPD at every
configuration, and unrolled in SX the factorisation is ~n³/6 operations.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["ldl_factor", "ldl_solve", "spd_solve"]


def ldl_factor(A: ca.SX) -> tuple[list[list], list]:
    """Unrolled LDLᵀ of a symmetric positive-definite A: (unit lower L by rows, diagonal d)."""
    n = A.shape[0]
    Lm: list[list] = [[None] * n for _ in range(n)]
    d: list = [None] * n
    for j in range(n):
        d[j] = A[j, j] - sum((Lm[j][k] ** 2 * d[k] for k in range(j)), ca.SX(0))
        for i in range(j + 1, n):
            acc = sum((Lm[i][k] * Lm[j][k] * d[k] for k in range(j)), ca.SX(0))
            Lm[i][j] = (A[i, j] - acc) / d[j]
    return Lm, d


def ldl_solve(Lm: list[list], d: list, b: ca.SX) -> ca.SX:
    """``A⁻¹ b`` from :func:`ldl_factor`'s factors (forward, diagonal, backward)."""
    n = len(d)
    z: list = [None] * n
    for i in range(n):
        z[i] = b[i] - sum((Lm[i][k] * z[k] for k in range(i)), ca.SX(0))
    x: list = [None] * n
    for i in reversed(range(n)):
        x[i] = z[i] / d[i] - sum((Lm[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))
    return ca.vertcat(*x)


def spd_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """``A⁻¹ b`` for a symmetric positive-definite A by an unrolled LDLᵀ (no pivoting needed).

    ~n³/6 + n² operations instead of the ~2n³ of a symbolic QR; D (the mass
    matrix with added mass) is SPD at every configuration.
    """
    return ldl_solve(*ldl_factor(A), b)
