"""An SX Function rebuilt instruction by instruction, each instruction's value open to a rule.

:func:`rebuild` walks a CasADi SX Function's instruction list (``instruction_id`` / ``_input`` /
``_output`` / ``_constant``) and evaluates it again on fresh symbols of its inputs: every
instruction first as it was, then through the caller's :data:`Rule`, which may hand back another
expression for it (an ``atan2`` as an ``atan``, a ``sin`` by angle addition, an ``fmin`` folded to
one side) and keeps whatever it tracks of the work slots. The swims' rewrites of their right-hand
sides and time terms (:mod:`symfish.swim.step`, :mod:`symfish.swim.stage_trig`,
:mod:`symfish.swim.steady_terms`) are such rules.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

__all__ = ["Instruction", "Rule", "rebuild"]


@dataclass(frozen=True)
class Instruction:
    """One instruction of an SX Function: its index, operation (``casadi.OP_*``), the work slots it
    reads (``inputs``; for ``OP_INPUT`` the input and its nonzero) and the one it writes."""

    k: int
    op: int
    inputs: tuple[int, ...]
    slot: int


#: ``rule(instruction, value, work) → value``: the expression the rebuilt Function takes for an
#: instruction, given the instruction as it was rebuilt (``value``) and the work slots before it
Rule = Callable[[Instruction, ca.SX, dict[int, ca.SX]], ca.SX]


def rebuild(fn: ca.Function, rule: Rule) -> tuple[list[ca.SX], list[ca.SX]] | None:
    """``fn``'s input symbols and its outputs rebuilt on them through ``rule``, or None where ``fn``
    has an instruction that is not elementwise (a call kept as a call: nothing to rebuild)."""
    args = [ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(fn.n_in())]
    outs = [ca.SX(fn.sparsity_out(i)) for i in range(fn.n_out())]
    work: dict[int, ca.SX] = {}
    for k in range(fn.n_instructions()):
        op, i, o = fn.instruction_id(k), fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_OUTPUT:
            outs[o[0]].nz[o[1]] = work[i[0]]
            continue
        if op == ca.OP_CALL:  # a Function kept as a call (``never_inline``): one input slot like a unary op
            return None
        if op == ca.OP_INPUT:
            value = args[i[0]].nz[i[1]]
        elif op == ca.OP_CONST:
            value = ca.SX(fn.instruction_constant(k))
        elif len(i) == 2:
            value = ca.SX.binary(op, work[i[0]], work[i[1]])
        elif len(i) == 1:
            value = ca.SX.unary(op, work[i[0]])
        else:  # no other kind of instruction is known
            return None
        work[o[0]] = rule(Instruction(k, op, tuple(i), o[0]), value, work)
    return args, outs
