"""User-defined body waves from a SymPy expression.

A Python callable ``builder(x, t, p, L)`` written with CasADi operations is
registered directly with :func:`symfish.waves.register_family`. A SymPy
expression in the symbols ``x`` (m), ``t`` (s), ``L`` (m) and named parameters
is translated here into such a builder with ``sympy.lambdify`` and a small
module dict that maps SymPy functions onto CasADi ones (:data:`CASADI_MODULE`).
User families default to the tailward convention: write the wave as you mean
it, e.g. ``a*sin(k*x - 2*pi*f*t)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import sympy as sp

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.registry import Family, ParamSpec, register_family
from symfish.waves.special import sinc

__all__ = ["CASADI_MODULE", "sympy_builder", "register_sympy_family"]

#: SymPy function name → CasADi function, used by ``sympy.lambdify``.
CASADI_MODULE: dict[str, Any] = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "exp": ca.exp,
    "log": ca.log,
    "sqrt": ca.sqrt,
    "Abs": ca.fabs,
    "sinh": ca.sinh,
    "cosh": ca.cosh,
    "tanh": ca.tanh,
    "asin": ca.asin,
    "acos": ca.acos,
    "atan": ca.atan,
    "atan2": ca.atan2,
    "sign": ca.sign,
    "floor": ca.floor,
    "ceiling": ca.ceil,
    "Min": ca.fmin,
    "Max": ca.fmax,
    "sinc": sinc,
    "pi": math.pi,
    "E": math.e,
}


def sympy_builder(expr: sp.Expr, params: Sequence[str]) -> Any:
    """Translate a SymPy expression into a builder ``(x, t, p, L) -> CasADi expression``.

    Raises WaveError naming any free symbol that is neither x, t, L nor a
    parameter, and any SymPy function CasADi has no counterpart for here.
    """
    if not isinstance(expr, sp.Basic):
        try:
            expr = sp.sympify(expr)
        except (sp.SympifyError, TypeError) as exc:
            raise WaveError(f"not a SymPy expression: {expr!r}") from exc
    names = ["x", "t", "L", *params]
    free = sorted(str(s) for s in expr.free_symbols)
    unknown = [s for s in free if s not in names]
    if unknown:
        raise WaveError("SymPy wave uses unknown symbols", [BadValue("symbols", unknown, f"only {', '.join(names)}")])
    funcs = sorted({type(f).__name__ for f in expr.atoms(sp.Function)} - set(CASADI_MODULE))
    if funcs:
        raise WaveError(
            "SymPy wave uses functions without a CasADi translation",
            [BadValue("functions", funcs, f"one of {', '.join(CASADI_MODULE)}")],
        )
    fn = sp.lambdify([sp.Symbol(n) for n in names], expr, modules=[CASADI_MODULE])

    def builder(x: Any, t: Any, p: Mapping[str, Any], L: Any) -> Any:
        return fn(x, t, L, *(p[n] for n in params)) + 0 * x  # + 0·x: always a CasADi expr

    builder.__doc__ = f"h(x, t) = {expr}"
    return builder


def register_sympy_family(
    name: str,
    expr: sp.Expr | str,
    params: Sequence[str | ParamSpec],
    defaults: Mapping[str, float] | None = None,
    *,
    convention: str = "tailward",
    replace: bool = False,
    roles: Mapping[str, str] | None = None,
) -> Family:
    """Register a family from a SymPy expression (or string) in x, t, L and ``params``.

    ``roles`` as in :func:`symfish.waves.register_family`, e.g.
    ``{"frequency": "f", "wave_number": "k"}``.
    """
    names = [p.name if isinstance(p, ParamSpec) else str(p) for p in params]
    builder = sympy_builder(expr, names)
    return register_family(
        name, builder, params, defaults, convention=convention, doc=builder.__doc__ or "", replace=replace, roles=roles
    )
