"""An RK step's later stages turn their angles' sin/cos from the step's start by angle addition.

A swim's right-hand side takes ``sin``/``cos`` of some of its state's entries directly (the base's
attitude angles, a servo-driven fish's joint angles). An explicit step's stage ``k > 1`` evaluates
it at ``x + δ``, with ``δ = a h k_{k−1}`` small (``h q̇``: a few milliradians at 1 ms), so
:func:`angle_addition` rebuilds the right-hand side with each such ``sin(x_i)``/``cos(x_i)`` as

``sin(x_i + δ_i) = s_i cos δ_i + c_i sin δ_i``,  ``cos(x_i + δ_i) = c_i cos δ_i − s_i sin δ_i``

from the start's ``s_i = sin x_i``, ``c_i = cos x_i`` (libm, once per step) and the Taylor series
of ``sin δ``, ``cos δ`` through ``δ¹¹``/``δ¹²`` (:func:`small_sincos`): no trigonometric call in
the later stages. The series' error is under ``|δ|¹³/13!``: below rounding for ``|δ| ≤ 0.2`` rad,
2·10⁻¹⁴ at 0.5, 1.6·10⁻¹⁰ at 1 (a step that turns a joint by a radian is far outside RK4's own
accuracy there); past that the polynomial grows without bound (0.2 at 5 rad), where a swim has
diverged either way and its samples' check stops it. Every other instruction is rebuilt as it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from symfish.compile.rebuild import Instruction, rebuild

__all__ = ["AngleAddition", "angle_addition", "small_sincos"]

#: Taylor coefficients of sin δ / δ and of cos δ in powers of z = δ² (through δ¹¹ and δ¹²)
_SIN = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(6))
_COS = tuple((-1) ** k / math.factorial(2 * k) for k in range(7))


def small_sincos(d: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(sin d, cos d) of a small angle ``d`` (rad) by their Taylor series through d¹¹ and d¹²
    (Horner's rule in ``d²``); error under ``|d|¹³/13!``."""
    z = d * d
    s, c = ca.SX(_SIN[-1]), ca.SX(_COS[-1])
    for a in reversed(_SIN[:-1]):
        s = s * z + a
    for a in reversed(_COS[:-1]):
        c = c * z + a
    return d * s, c


@dataclass(frozen=True)
class AngleAddition:
    """A right-hand side ``f(x, p, T)`` rebuilt as ``f_turned(x, p, T, s, c, d)``: ``f`` at ``x``
    with ``sin``/``cos`` of ``x[angles]`` from ``s = sin(x₀[angles])``, ``c = cos(x₀[angles])`` of
    a state ``x₀`` and ``d = x[angles] − x₀[angles]`` (:func:`angle_addition`)."""

    turned: ca.Function
    angles: tuple[int, ...]  #: the entries of x whose sin/cos the right-hand side takes


def angle_addition(fn: ca.Function) -> AngleAddition | None:
    """:class:`AngleAddition` of ``fn`` (an SX Function whose first input is the state), or None
    when it takes no ``sin``/``cos`` of an entry of its first input."""
    state: dict[int, int] = {}  # work slot → the entry of x it holds as read
    turned: dict[int, tuple[ca.SX, ca.SX, ca.SX, ca.SX, ca.SX]] = {}  # entry → s, c, d, sin, cos

    def rule(ins: Instruction, value: ca.SX, work: dict[int, ca.SX]) -> ca.SX:
        entry = state.get(ins.inputs[0]) if ins.op in (ca.OP_SIN, ca.OP_COS) else None
        if ins.op == ca.OP_INPUT and ins.inputs[0] == 0:
            state[ins.slot] = ins.inputs[1]
        else:
            state.pop(ins.slot, None)  # the slot is overwritten (what it held of x too)
        if entry is None:
            return value
        if entry not in turned:
            turned[entry] = _turned(entry)
        return turned[entry][3 if ins.op == ca.OP_SIN else 4]

    rebuilt = rebuild(fn, rule)
    if rebuilt is None or not turned:
        return None
    (args, outs), angles = rebuilt, tuple(sorted(turned))
    s, c, d = (ca.vertcat(*(turned[e][j] for e in angles)) for j in range(3))
    names = [*fn.name_in(), "s", "c", "d"]
    return AngleAddition(ca.Function(f"{fn.name()}_turned", [*args, s, c, d], outs, names, fn.name_out()), angles)


def _turned(entry: int) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX, ca.SX]:
    """Symbols ``s``, ``c``, ``d`` of one angle and its sin and cos at ``x₀ + d`` from them."""
    s, c, d = (ca.SX.sym(f"{name}_{entry}") for name in "scd")
    sd, cd = small_sincos(d)
    return s, c, d, s * cd + c * sd, c * cd - s * sd
