"""Readable views of derived expressions: entries, LaTeX, operation counts.

``show(dyn, "D")`` (or ``"h"``, ``"C"``, ``"c"``, ``"T_0_2"`` — the transform
from frame 0 to frame 2 —, or one entry such as ``"D[3,4]"``) returns a
:class:`Shown` with the SymPy form of the selection, its operation count and
the symbols it contains. Indices are 0-based, as in NumPy.

D, C, h and c do not change when the whole fish is shifted or turned about
the vertical (gravity is along world z; the water forces are taken in the
links' own frames), so in those the base's ``x, y, z, psi`` are set to 0 —
exactly, not as an approximation; the sums over them cancel only after
trigonometric identities SymPy would take minutes to find
(:attr:`Shown.invariant` names them).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import symengine as se
import sympy as sp

from symfish.derive.dynamics import SymbolicDynamics
from symfish.derive.kinematics import dh_transform
from symfish.derive.options import WHAT_HELP
from symfish.infra.errors import DerivationError

__all__ = ["Shown", "show", "WHAT_HELP", "INVARIANT"]

_ENTRY = re.compile(r"^(D|C|h|c)\[(\d+)(?:,\s*(\d+))?\]$")
_FRAME = re.compile(r"^T_(\d+)_(\d+)$")


@dataclass(frozen=True)
class Shown:
    """A selected expression (SymPy) with its operation count and free symbols."""

    label: str
    expr: sp.Basic
    operations: int
    symbols: tuple[str, ...]
    invariant: tuple[str, ...] = ()  #: base coordinates the selection does not depend on (set to 0)

    def text(self) -> str:
        """Plain-text rendering (``sympy.pretty``-free, one line per entry)."""
        if isinstance(self.expr, sp.MatrixBase):
            rows, cols = self.expr.shape
            lines = [
                f"{self.label}[{i},{j}] = {self.expr[i, j]}"
                for i in range(rows)
                for j in range(cols)
                if self.expr[i, j] != 0
            ]
            return "\n".join(lines) or f"{self.label} = 0"
        return f"{self.label} = {self.expr}"

    def latex(self) -> str:
        """LaTeX for a paper."""
        return f"{self.label} = {sp.latex(self.expr)}"


def _frame(dyn: SymbolicDynamics, i: int, j: int) -> se.DenseMatrix:
    frames = dyn.kin.frames
    if not (0 <= i < len(frames) and 0 <= j < len(frames)):
        raise DerivationError(f"frame index out of range in T_{i}_{j}: frames are 0..{len(frames) - 1}")
    return frames[i].inv() * frames[j] if i else _relative_to_head(dyn, j)


def _relative_to_head(dyn: SymbolicDynamics, j: int) -> se.DenseMatrix:
    """T_0_j: the chain from the head without the base pose (product of DH rows)."""
    nb = dyn.n_q - len(dyn.params.dh)
    T = se.eye(4)
    for k in range(j):
        theta0, d, a, alpha = dyn.params.dh[k]
        T = T * dh_transform(theta0 + dyn.kin.q[nb + k], d, a, alpha)
    return T


def _select(dyn: SymbolicDynamics, what: str) -> se.Basic | se.DenseMatrix:
    matrices = {"D": dyn.D, "C": dyn.C, "h": dyn.h, "c": dyn.c}
    if what in matrices:
        return matrices[what]
    if m := _ENTRY.match(what):
        M = matrices[m.group(1)]
        i, j = int(m.group(2)), int(m.group(3) or 0)
        if not (i < M.rows and j < M.cols):
            raise DerivationError(f"{what}: index out of range for a {M.rows}×{M.cols} matrix")
        return M[i, j]
    if m := _FRAME.match(what):
        return _frame(dyn, int(m.group(1)), int(m.group(2)))
    raise DerivationError(f"cannot show {what!r}: use {WHAT_HELP}")


#: Base coordinates D, C, h and c do not depend on (a shift, a turn about the vertical).
INVARIANT = ("x", "y", "z", "psi")


def show(dyn: SymbolicDynamics, what: str) -> Shown:
    """The expression ``what`` of a derivation, as SymPy, with counts (see the module docstring)."""
    what = what.strip()
    sel = _select(dyn, what)
    invariant: tuple[str, ...] = ()
    if not _FRAME.match(what):
        base = list(dyn.kin.q)[: dyn.n_q - len(dyn.params.dh)]
        fixed = [s for s in base if str(s) in INVARIANT]
        sel = sel.subs({s: 0 for s in fixed})
        invariant = tuple(str(s) for s in fixed)
    expr = sp.Matrix(sp.sympify(sel)) if isinstance(sel, se.DenseMatrix) else sp.sympify(sel)
    ops = int(sp.count_ops(expr))
    names = tuple(sorted(str(s) for s in expr.free_symbols))
    return Shown(what, expr, ops, names, invariant)
