"""Symbolic derivation: DH kinematics and the Lagrange–Euler matrices D, h, C, c.

The heavy differentiation runs on SymEngine (SymPy's C++ core); results are
SymEngine matrices that convert losslessly to SymPy (``sympy.sympify``) for
display, LaTeX and user code. See :func:`derive_dynamics`.
"""

from symfish.derive.dynamics import SymbolicDynamics, derive_dynamics
from symfish.derive.kinematics import Kinematics, derive_kinematics
from symfish.derive.params import ChainParameters, chain_parameters

__all__ = [
    "ChainParameters",
    "Kinematics",
    "SymbolicDynamics",
    "chain_parameters",
    "derive_dynamics",
    "derive_kinematics",
]
