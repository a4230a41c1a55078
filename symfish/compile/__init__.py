"""Compilation: SymEngine/SymPy → CasADi SX → named Functions, C code and shared libraries."""

from symfish.compile.functions import FUNCTION_NAMES, Dynamics, compile_dynamics
from symfish.compile.translate import to_casadi

__all__ = ["Dynamics", "FUNCTION_NAMES", "compile_dynamics", "to_casadi"]
