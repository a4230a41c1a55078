"""A prescribed swim's time terms rebuilt for the time after its smooth start.

:func:`steady_terms` takes a time split's ``terms(t, p)`` (:func:`symfish.swim.step.time_split`:
the joint wave, the joints' geometry, ``D(q₀)``'s factors) and rebuilds it instruction by
instruction for ``t`` past the ramp: each ``fmin``/``fmax`` of affine functions of ``t`` folded to
the side it takes there, and each ``sin``/``cos`` of a chord fit's aim ``atan2(u, v)`` (plus
constants that cancel exactly) evaluated as ``u/r``, ``v/r`` without a trigonometric call. The
same values to rounding; :mod:`symfish.swim.integrator` runs the rebuilt step on the samples past
the ramp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import casadi as ca

from symfish.compile.rebuild import Instruction, rebuild

__all__ = ["SteadyTerms", "steady_terms"]


@dataclass(frozen=True)
class SteadyTerms:
    """A time split's ``terms(t, p)`` rebuilt for ``t ≥ t_from_s`` (:func:`steady_terms`): the
    same values to rounding, with ``sin``/``cos`` of an aim ``atan2(u, v)`` as ``u/√(u²+v²)``,
    ``v/√(u²+v²)``."""

    terms: ca.Function
    t_from_s: float  #: -inf: the rebuilt terms hold at every time


def steady_terms(fn: ca.Function) -> SteadyTerms | None:
    """``fn`` (``terms(t, p) → T``, an SX Function) where its ``fmin``/``fmax`` of affine functions
    of ``t`` have settled (a smooth start's ramp clipped at 1: from the last breakpoint on, plus
    10⁻⁶ of it), each folded to the side it takes there, and every ``sin``/``cos`` of an angle that
    is an ``atan2(u, v)`` or ``atan(w)`` plus constants that cancel exactly (a joint's offset added
    back to the aim it was taken from) evaluated without a trigonometric call: ``sin = u/r``,
    ``cos = v/r``, ``1/r = √(r²)/r²``, ``r² = u² + v²`` (the chord fits aim every joint with one; the dynamics turn
    by ``θ₀ + q``). The same values to rounding. None when nothing is rewritten."""
    t0, breaks = -math.inf, _rebuild(fn, None)[1]
    for _ in range(8):  # a folded fmin/fmax is affine again: its user's breakpoint comes next
        if not breaks or max(breaks) < t0:
            break
        t0 = max(breaks) + 1e-6 * max(1.0, abs(max(breaks)))
        breaks = _rebuild(fn, t0)[1]
    else:
        return None
    steady, _, turned = _rebuild(fn, t0)
    return SteadyTerms(steady, t0) if turned else None


def _rebuild(fn: ca.Function, t0: float | None) -> tuple[ca.Function, list[float], int]:
    """``fn`` rebuilt instruction by instruction (``t0`` None: as it is, collecting the breakpoints
    of its ``fmin``/``fmax`` of affine functions of its first input; else folded for ``t ≥ t0`` and
    the aims' trigonometry rewritten); the breakpoints and the count of rewritten calls."""
    aff: dict[int, tuple[float, float] | None] = {}  # work slot → its value = slope·t + offset
    ang: dict[int, tuple[ca.SX, ca.SX, Fraction] | None] = {}  # work slot → value = atan2(u, v) + offset
    breaks: list[float] = []
    turned = 0
    scalar_t = fn.sparsity_in(0).nnz() == 1

    def rule(ins: Instruction, value: ca.SX, work: dict[int, ca.SX]) -> ca.SX:
        nonlocal turned
        op, i = ins.op, ins.inputs
        form, angle = None, None
        if op == ca.OP_INPUT:
            form = (1.0, 0.0) if i == (0, 0) and scalar_t else None
        elif op == ca.OP_CONST:
            form = (0.0, float(value)) if math.isfinite(float(value)) else None
        elif len(i) == 2 and op in (ca.OP_FMIN, ca.OP_FMAX):
            d = _difference(aff.get(i[0]), aff.get(i[1]))
            if d is not None and d[0] != 0.0:
                breaks.append(-d[1] / d[0])
            side = _side(d, t0) if t0 is not None else 0
            if side:  # x > y (side 1) or x < y (-1) at every t ≥ t0
                keep = i[0] if (side > 0) == (op == ca.OP_FMAX) else i[1]
                value, form, angle = work[keep], aff.get(keep), ang.get(keep)
        elif len(i) == 2:
            form = _affine(op, aff.get(i[0]), aff.get(i[1]))
            if t0 is not None:
                angle = _angle(op, value, [work[i[0]], work[i[1]]], [ang.get(i[0]), ang.get(i[1])])
        else:
            x, angle_x = work[i[0]], ang.get(i[0])
            if t0 is not None and op in (ca.OP_SIN, ca.OP_COS) and angle_x is not None and angle_x[2] == 0:
                u, v, _ = angle_x
                r2 = _sq(_bare(v)) + _sq(_bare(u))
                inv = ca.sqrt(r2) / r2  # 1/r, not as 1/x: CasADi would turn each product with it into a division
                value, turned = (u if op == ca.OP_SIN else v) * inv, turned + 1
            else:
                form = _affine(op, aff.get(i[0]), None)
                if t0 is not None and op == ca.OP_ATAN:
                    angle = (x, ca.SX(1.0), Fraction(0))
                elif t0 is not None:
                    angle = _angle(op, value, [x], [angle_x])
        aff[ins.slot], ang[ins.slot] = form, angle
        return value

    rebuilt = rebuild(fn, rule)
    if rebuilt is None:  # not an elementwise operation: nothing to rebuild
        return fn, [], 0
    args, outs = rebuilt
    return ca.Function(fn.name(), args, ca.cse(outs), fn.name_in(), fn.name_out()), breaks, turned


def _sq(x: ca.SX) -> ca.SX:
    return ca.SX.unary(ca.OP_SQ, x)


def _bare(x: ca.SX) -> ca.SX:
    """``x`` without a leading negation (the same square)."""
    return x.dep(0) if x.is_op(ca.OP_NEG) else x


def _difference(a: tuple | None, b: tuple | None) -> tuple[float, float] | None:
    return None if a is None or b is None else (a[0] - b[0], a[1] - b[1])


def _side(d: tuple | None, t0: float) -> int:
    """1 if the affine ``d`` (slope, offset) is positive at every ``t ≥ t0``, -1 if negative, else 0."""
    if d is None or not math.isfinite(t0):
        return 0
    v, tol = d[0] * t0 + d[1], 1e-9 * (abs(d[0] * t0) + abs(d[1]) + 1.0)
    if d[0] >= 0.0 and v > tol:
        return 1
    if d[0] <= 0.0 and v < -tol:
        return -1
    return 0


def _affine(op: int, a: tuple | None, b: tuple | None) -> tuple[float, float] | None:
    """The affine form (slope, offset) in t of ``op`` on affine forms ``a``, ``b`` (None: not affine)."""
    if op in (ca.OP_NEG, ca.OP_TWICE) and a is not None:
        return (-a[0], -a[1]) if op == ca.OP_NEG else (2 * a[0], 2 * a[1])
    if a is None or b is None:
        return None
    if op in (ca.OP_ADD, ca.OP_SUB):
        s = 1.0 if op == ca.OP_ADD else -1.0
        return (a[0] + s * b[0], a[1] + s * b[1])
    if op == ca.OP_MUL and (a[0] == 0.0 or b[0] == 0.0):
        return (a[0] * b[1] + b[0] * a[1], a[1] * b[1])
    if op == ca.OP_DIV and b[0] == 0.0 and b[1] != 0.0:
        return (a[0] / b[1], a[1] / b[1])
    return None


def _angle(op: int, value: ca.SX, xs: list[ca.SX], angles: list) -> tuple | None:
    """``value``'s angle form (``atan2(u, v) + offset``, the offset exact) from its operands'."""
    for x, a in zip(xs, angles, strict=True):  # a simplification that returned an operand (1·x, x + 0)
        if a is not None and ca.is_equal(value, x, 0):
            return a
    if op == ca.OP_ATAN2:
        return (xs[0], xs[1], Fraction(0))
    if op in (ca.OP_ADD, ca.OP_SUB) and len(xs) == 2:
        (a, b), (x, y) = angles, xs
        if a is not None and y.is_constant():
            return (a[0], a[1], a[2] + (1 if op == ca.OP_ADD else -1) * Fraction(float(y)))
        if op == ca.OP_ADD and b is not None and x.is_constant():
            return (b[0], b[1], b[2] + Fraction(float(x)))
    return None
