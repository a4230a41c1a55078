"""Symbolic derivation: DH kinematics and the Lagrange–Euler matrices D, h, C, c.

The heavy differentiation runs on SymEngine (SymPy's C++ core); results are
SymEngine matrices that convert losslessly to SymPy (``sympy.sympify``) for
display, LaTeX and user code. See :func:`derive_dynamics`.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "ChainParameters",
    "Kinematics",
    "SymbolicDynamics",
    "chain_parameters",
    "derive_dynamics",
    "derive_kinematics",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.derive.dynamics": ("SymbolicDynamics", "derive_dynamics"),
        "symfish.derive.kinematics": ("Kinematics", "derive_kinematics"),
        "symfish.derive.params": ("chain_parameters",),
        "symfish.derive.chain": ("ChainParameters",),
    },
)
