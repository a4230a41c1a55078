"""An RK4 step's time terms at ``t + h/2`` and ``t + h``, the second's angles from the first's.

A servo-driven swim's time terms hold its joints' reference angles: each an ``atan2(u, v)`` of a
chord fit's aim vector (or ``atan(w)``, :func:`symfish.swim.step.time_split`), two libm calls per
joint and step, on the step's critical path. Between ``t + h/2`` and ``t + h`` an aim turns by a
small angle, so :func:`paired_terms` evaluates the terms at ``t + h/2`` as they are and rebuilds
those at ``t + h`` with each angle as

``θ(t + h) = θ(t + h/2) + atan(w)``,  ``w = (v₁u₂ − u₁v₂) / (v₁v₂ + u₁u₂)``

(the turn from aim ``(v₁, u₁)`` to ``(v₂, u₂)``), ``atan`` of the small ``w`` by its Taylor series
through ``w²¹`` (error under ``|w|²³/23``: rounding for ``|w| ≤ 0.2`` rad, 5·10⁻⁹ at 0.5) and the
sum put back into ``[−π, π)`` where it crosses ``atan2``'s cut. Every other instruction is
rebuilt as it was: the same terms to rounding, with no inverse-trigonometric call at ``t + h``.
"""

from __future__ import annotations

import math

import casadi as ca

from symfish.compile.rebuild import Instruction, rebuild

__all__ = ["paired_terms", "small_atan"]

#: Taylor coefficients of atan w / w in powers of z = w² (through w²¹)
_ATAN = tuple((-1) ** k / (2 * k + 1) for k in range(11))


def small_atan(w: ca.SX) -> ca.SX:
    """atan w (rad) of a small ``w`` by its Taylor series through w²¹ (Horner's rule in ``w²``);
    error under ``|w|²³/23``."""
    z, a = w * w, ca.SX(_ATAN[-1])
    for c in reversed(_ATAN[:-1]):
        a = a * z + c
    return w * a


def paired_terms(fn: ca.Function, h: float) -> ca.Function | None:
    """``pair(t, p) → (T(t + h/2), T(t + h))`` of ``fn`` (``terms(t, p) → T``, an SX Function), the
    angles of its ``atan2``/``atan`` at ``t + h`` from those at ``t + h/2`` (module docstring); None
    when it has none, or an instruction that is not elementwise."""
    if fn.n_out() != 1:
        return None
    aims: dict[int, tuple[ca.SX, ca.SX, ca.SX]] = {}  # instruction → u, v, angle at t + h/2

    def half(ins: Instruction, value: ca.SX, work: dict[int, ca.SX]) -> ca.SX:
        if ins.op in (ca.OP_ATAN2, ca.OP_ATAN):
            aims[ins.k] = (*_aim(ins, work), value)
        return value

    first = rebuild(fn, half)
    if first is None or not aims:
        return None
    order = sorted(aims)
    t, p = (ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(2))
    outs = [first[1][0], *(ca.vertcat(*(aims[k][j] for k in order)) for j in range(3))]
    at_half = ca.Function("half", first[0], outs)
    T2, u1, v1, angle1 = at_half(t + h / 2, p)
    index = {k: n for n, k in enumerate(order)}

    def full(ins: Instruction, value: ca.SX, work: dict[int, ca.SX]) -> ca.SX:
        if ins.k not in index:
            return value
        n, (u2, v2) = index[ins.k], _aim(ins, work)
        turn = small_atan((v1[n] * u2 - u1[n] * v2) / (v1[n] * v2 + u1[n] * u2))
        angle = angle1[n] + turn
        return angle - 2 * math.pi * ca.floor((angle + math.pi) / (2 * math.pi)) if ins.op == ca.OP_ATAN2 else angle

    second = rebuild(fn, full)
    if second is None:
        return None
    at_full = ca.Function("full", [*second[0], t, p], second[1])
    T4 = at_full(t + h, p, t, p)
    return ca.Function(f"{fn.name()}_paired", [t, p], [T2, T4], ["t", "p"], ["T2", "T4"])


def _aim(ins: Instruction, work: dict[int, ca.SX]) -> tuple[ca.SX, ca.SX]:
    """``(u, v)`` of an ``atan2(u, v)`` (``atan(w)``: ``(w, 1)``)."""
    if ins.op == ca.OP_ATAN2:
        return work[ins.inputs[0]], work[ins.inputs[1]]
    return work[ins.inputs[0]], ca.SX(1.0)
