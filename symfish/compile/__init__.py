"""Compilation: SymEngine/SymPy → CasADi SX → named Functions, C code and shared libraries."""

from symfish.infra.lazy import lazy_exports

__all__ = ["Dynamics", "FUNCTION_NAMES", "compile_dynamics", "to_casadi"]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.compile.functions": ("FUNCTION_NAMES", "compile_dynamics"),
        "symfish.compile.functionset": ("Dynamics",),
        "symfish.compile.translate": ("to_casadi",),
    },
)
