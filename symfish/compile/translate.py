"""SymPy / SymEngine expressions → CasADi SX, through common-subexpression elimination.

:func:`to_casadi` runs ``cse`` (SymEngine's for SymEngine input, SymPy's for
SymPy input), then maps every node onto the matching SX operation. Symbols are
looked up in a mapping to SX (or numbers, which CasADi folds into constants).
An expression the translator does not know raises a DerivationError naming it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import casadi as ca
import symengine

from symfish.infra.errors import DerivationError

__all__ = ["to_casadi", "FUNCTIONS"]

#: SymPy/SymEngine function class name → CasADi operation
FUNCTIONS: dict[str, Callable[..., Any]] = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "exp": ca.exp,
    "log": ca.log,
    "sqrt": ca.sqrt,
    "Abs": ca.fabs,
    "sign": ca.sign,
    "tanh": ca.tanh,
    "sinh": ca.sinh,
    "cosh": ca.cosh,
    "asin": ca.asin,
    "acos": ca.acos,
    "atan": ca.atan,
    "atan2": ca.atan2,
    "Max": ca.fmax,
    "Min": ca.fmin,
    "erf": ca.erf,
}
_CONSTANTS = {"Pi": math.pi, "pi": math.pi, "E": math.e, "Exp1": math.e}


def _power(base: Any, exponent: Any, exact_exponent: Any) -> Any:
    if exact_exponent is not None:
        if exact_exponent == 2:
            return base * base
        if exact_exponent == -1:
            return 1 / base
        if exact_exponent == 0.5:
            return ca.sqrt(base)
        if float(exact_exponent).is_integer():
            return ca.constpow(base, exact_exponent)
    return ca.power(base, exponent)


class _Translator:
    def __init__(self, symbols: Mapping[str, Any]) -> None:
        self.symbols = dict(symbols)
        self.memo: dict[Any, Any] = {}

    def __call__(self, expr: Any) -> Any:
        hit = self.memo.get(expr)
        if hit is not None:
            return hit
        out = self._node(expr)
        self.memo[expr] = out
        return out

    def _node(self, expr: Any) -> Any:
        kind = type(expr).__name__
        if getattr(expr, "is_Number", False):
            return float(expr)
        if kind in _CONSTANTS:
            return _CONSTANTS[kind]
        if getattr(expr, "is_Symbol", False):
            try:
                return self.symbols[str(expr)]
            except KeyError:
                raise DerivationError(
                    f"symbol {str(expr)!r} has no CasADi value; known: {', '.join(sorted(self.symbols))}"
                ) from None
        args = [self(a) for a in expr.args]
        if kind == "Add":
            return _fold(args, lambda a, b: a + b)
        if kind == "Mul":
            return _fold(args, lambda a, b: a * b)
        if kind == "Pow":
            exponent = expr.args[1]
            exact = float(exponent) if getattr(exponent, "is_Number", False) else None
            return _power(args[0], args[1], exact)
        fn = FUNCTIONS.get(kind)
        if fn is None:
            raise DerivationError(f"cannot translate {kind} ({str(expr)[:80]}) to CasADi")
        return fn(*args)


def _fold(args: list[Any], op: Callable[[Any, Any], Any]) -> Any:
    out = args[0]
    for a in args[1:]:
        out = op(out, a)
    return out


def _cse(exprs: Sequence[Any]) -> tuple[list[tuple[Any, Any]], list[Any]]:
    if exprs and type(exprs[0]).__module__.startswith("symengine"):
        return symengine.cse(list(exprs))
    import sympy

    return sympy.cse(list(exprs), order="none")


def to_casadi(exprs: Sequence[Any], symbols: Mapping[str, Any], cse: bool = True) -> list[Any]:
    """Translate expressions to SX given ``symbols`` (name → SX or number)."""
    flat = [e if hasattr(e, "args") else _sympify(e) for e in exprs]
    tr = _Translator(symbols)
    if not cse or not flat:
        return [tr(e) for e in flat]
    replacements, reduced = _cse(flat)
    for sym, sub in replacements:
        tr.symbols[str(sym)] = tr(sub)
    return [tr(e) for e in reduced]


def _sympify(value: Any) -> Any:
    return symengine.sympify(value)
