"""One integration step of a swim: the three methods, and the RK4 step with its time terms.

Three methods:

* ``"rk4"`` — classical Runge–Kutta, 4th order, explicit: :func:`build_step`
  is a CasADi SX Function ``step(xa, p) → (xa_next, P)`` (P the servo power at
  x, W; ``xa`` the state and any time-only terms it hands on, :func:`cached_terms`)
  that :mod:`symfish.swim.simulate` repeats in a compiled ``mapaccum``;
* ``"rosw"`` — ROS34PW2, a Rosenbrock-W step with the servo loop linearly implicit
  (:mod:`symfish.swim.rosw`, torque mode only), the same ``step(x, p) → (x_next, P)``:
  its step is bounded by accuracy, not by the stiffest servo/link mode;
* ``"cvodes"`` — SUNDIALS CVODES through ``casadi.integrator``: variable-order
  BDF with Newton iterations on the exact (AD) Jacobian and local error
  control (``RTOL``, ``ATOL``), its step bounded by the user's ``dt``. It is
  for fish too stiff for an explicit step.

Which method and step a swim takes, from its stiffness and a pilot's accuracy, is
:mod:`symfish.swim.step_choice`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from symfish.compile.rebuild import Instruction, rebuild
from symfish.infra.errors import SimulationError
from symfish.swim.paired_terms import paired_terms
from symfish.swim.rosw import build_rosw_step
from symfish.swim.stage_trig import AngleAddition, angle_addition
from symfish.swim.swimmer import SwimSystem

__all__ = [
    "METHODS",
    "build_step",
    "rk4_body",
    "stage_calls",
    "turned_angles",
    "kept_as_call",
    "built_call",
    "STAGE_CALL_MIN",
    "cached_terms",
    "time_split",
    "TimeSplit",
    "RTOL",
    "ATOL",
]

METHODS = ("rk4", "rosw", "cvodes")
#: the operations of one RK4 stage over which a swim's step calls it rather than repeating it
#: (:func:`stage_calls`): between the bundled planar fish's stages (431–1 151 operations), which
#: are better inlined, and ``paper_fish_3d``'s (1 693, 2 177), better called (the benchmarks page)
STAGE_CALL_MIN = 1500
#: CVODES relative and absolute tolerances (state in m, rad, m/s, rad/s).
RTOL, ATOL = 1e-7, 1e-9


def build_step(
    system: SwimSystem, h: float, method: str = "rk4", calls: bool = False, steady: ca.Function | None = None
) -> ca.Function:
    """``step(xa, p) → (xa_next, P)``: one RK4 step of length ``h`` (s); P the servo power at x (W).

    ``xa = (x, T)``: the state, then the terms of the right-hand side and the servo power that
    depend on time and the parameters alone (:func:`time_split`: the joint wave, and in a
    prescribed swim without a controller the joint angles' trigonometry, ``D(q₀)``'s factors and
    the rest of the chain's geometry). The step evaluates them at ``t + h/2`` (stages 2 and 3)
    and ``t + h`` and hands the latter on as the next step's ``T(t)``, so consecutive steps do not
    compute them twice (:func:`cached_terms` counts them; the compiled swim computes the first at
    its start). The arithmetic is the right-hand side's, regrouped. ``steady``: terms to take
    instead (``terms(t, p) → T``, the steady terms of :mod:`symfish.swim.steady_terms`, valid from
    their ``t_from_s`` on: the caller picks the step), at both times as they are. ``calls``: as
    :func:`rk4_body`'s, and then the terms at the two times (when not paired) one Function called
    twice.
    """
    if method == "rosw":
        return build_rosw_step(system, h)
    if method != "rk4":
        raise SimulationError(f"no fixed step for method {method!r}; the fixed steps are 'rk4' and 'rosw'")
    split, nx, calls = time_split(system), system.n_x, calls and stage_calls(system)
    xa, p = ca.SX.sym("x", nx + split.terms.size1_out(0)), ca.SX.sym("p", system.n_p)
    pair = _paired_terms(system, h) if steady is None else None
    if pair is not None:
        T2, T4 = pair(xa[0], p)
    else:
        terms, name = (split.terms, "terms") if steady is None else (steady, "steady terms")
        terms = built_call(system, name, terms) if calls else terms
        T2, T4 = terms(xa[0] + h / 2, p), terms(xa[0] + h, p)
    xp = rk4_body(system, h, calls)(xa, p, T2, T4)
    return ca.Function("rk4_step", [xa, p], [ca.cse(xp)], ["x", "p"], ["xp"])


def rk4_body(system: SwimSystem, h: float, calls: bool = False, trig: ca.Function | None = None) -> ca.Function:
    """:func:`build_step`'s RK4 step with its time terms at ``t + h/2`` and ``t + h`` as inputs:
    ``rk4_body(xa, p, T2, T4) → (xa_next, P)`` (a caller may compute them another way). Stages 2–4
    take the sin/cos of the state's angles from the start's by angle addition
    (:mod:`symfish.swim.stage_trig`): the same step to rounding, no sin/cos of a state entry after
    stage 1 (those of other terms, and ``atan2``, stay calls).

    ``calls=True`` where :func:`stage_calls`: the four stages are one Function called four
    times (:func:`kept_as_call`; stage 1 the angle-added one at a zero turn, whose sin and cos
    are then the start's to the bit, but for the sign of a zero), not four copies of the
    right-hand side in one straight line: the same values, one copy of the stage's code instead
    of four (what the swims of :func:`symfish.swim.integrator.build_integrator` take; the lane
    kernels, which emit no calls, do not). ``trig``: a Function ``trig(a) → (sin a, cos a)`` of the
    start's angles (:func:`turned_angles`) that the step calls instead of ``sin`` and ``cos``
    (:func:`symfish.compile.time_lanes.angle_lanes`: the same values to rounding); stage 1 is then
    the angle-added one at a zero turn too."""
    split, nx, calls = time_split(system), system.n_x, calls and stage_calls(system)
    nT = split.terms.size1_out(0)
    xa, p = ca.SX.sym("x", nx + nT), ca.SX.sym("p", system.n_p)
    T2, T4 = ca.SX.sym("T2", nT), ca.SX.sym("T4", nT)
    x, T1 = xa[:nx], xa[nx:]
    turn = _angle_addition(system)
    if turn is None:
        f = built_call(system, "stage", split.rhs) if calls else split.rhs  # no angle in a sine
        k1, power = f(x, p, T1)
        k2 = f(x + h / 2 * k1, p, T2)[0]
        k3 = f(x + h / 2 * k2, p, T2)[0]
        k4 = f(x + h * k3, p, T4)[0]
    else:
        a = list(turn.angles)
        s, c = trig(x[a]) if trig is not None else (ca.sin(x[a]), ca.cos(x[a]))  # stage 1's own
        g = built_call(system, "turned stage", turn.turned) if calls else turn.turned
        turned_first = calls or trig is not None  # else stage 1's own sin/cos, merged with s and c
        k1, power = g(x, p, T1, s, c, ca.SX.zeros(len(a))) if turned_first else split.rhs(x, p, T1)
        k2 = g(x + h / 2 * k1, p, T2, s, c, h / 2 * k1[a])[0]
        k3 = g(x + h / 2 * k2, p, T2, s, c, h / 2 * k2[a])[0]
        k4 = g(x + h * k3, p, T4, s, c, h * k3[a])[0]
    xn = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("rk4_body", [xa, p, T2, T4], [ca.cse(ca.vertcat(xn, T4, power))], ["x", "p", "T2", "T4"], ["xp"])


def turned_angles(system: SwimSystem) -> tuple[int, ...]:
    """The entries of ``system``'s state whose sin/cos its right-hand side takes (none: ``()``):
    an RK4 step takes them once, at its start (:func:`rk4_body`)."""
    turn = _angle_addition(system)
    return () if turn is None else turn.angles


def stage_calls(system: SwimSystem) -> bool:
    """Whether the RK4 step of ``system``'s swims calls its stages (:func:`rk4_body` with
    ``calls``): one stage has over :data:`STAGE_CALL_MIN` operations."""
    turn = _angle_addition(system)
    return (time_split(system).rhs if turn is None else turn.turned).n_instructions() > STAGE_CALL_MIN


def kept_as_call(fn: ca.Function) -> ca.Function:
    """``fn`` (an SX Function) as a Function that stays one call where an SX expression uses it
    (CasADi's ``never_inline``): generated C calls it rather than repeating its body at every use."""
    args = [ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(fn.n_in())]
    return ca.Function(f"{fn.name()}_call", args, fn.call(args), fn.name_in(), fn.name_out(), {"never_inline": True})


def built_call(system: SwimSystem, name: str, fn: ca.Function) -> ca.Function:
    """:func:`kept_as_call` of ``fn``, built once per system under ``name`` (one name per Function
    it is asked for): one Function for every step that uses it, so the generated C holds one copy."""
    return system.built((f"{name} call",), lambda: kept_as_call(fn))


@dataclass(frozen=True)
class TimeSplit:
    """A swim's right-hand side split by what its terms depend on: ``terms(t, p) → T`` (every
    largest subexpression of ``ẋ`` and the servo power of ``t`` and ``p`` alone) and
    ``rhs(x, p, T) → (ẋ, P)``, the rest; ``rhs(x, p, terms(x[0], p))`` is ``(ẋ, P)`` at x."""

    terms: ca.Function
    rhs: ca.Function


def time_split(system: SwimSystem) -> TimeSplit:
    """The :class:`TimeSplit` of ``system`` (``casadi.extract_parametric``), built once per system."""
    return system.built(("time split",), lambda: _split(system))


def _split(system: SwimSystem) -> TimeSplit:
    """:func:`time_split`'s answer, built."""
    fns, x, p = system.functions, ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
    both = ca.cse(ca.vertcat(fns["rhs"](x, p), fns["power"](x, p)))  # one graph: shared terms once
    rest, symbols, values = ca.extract_parametric(both, ca.vertcat(x[0], p))
    T = ca.vertcat(*symbols) if symbols else ca.SX(0, 1)
    t = ca.SX.sym("t")
    terms = ca.substitute([ca.vertcat(*values) if values else ca.SX(0, 1)], [x[0]], [t])[0]
    nx = system.n_x
    return TimeSplit(
        _atan_of_ratio(ca.Function("swim_time_split", [t, p], [terms], ["t", "p"], ["T"])),
        ca.Function("swim_rhs_split", [x, p, T], [rest[:nx], rest[nx]], ["x", "p", "T"], ["xdot", "P"]),
    )


def _atan_of_ratio(fn: ca.Function) -> ca.Function:
    """``fn`` (an SX Function) with every ``atan2(y, c)`` of a finite constant ``c > 0`` evaluated
    as ``atan(y/c)`` (rad): the same angle to rounding, with a cheaper call than ``atan2`` (the
    planar chord fit aims each joint with one, two per time point on the paper fish). Every other
    operation is rebuilt as it was."""
    if not any(fn.instruction_id(k) == ca.OP_ATAN2 for k in range(fn.n_instructions())):
        return fn
    consts: dict[int, float] = {}  # work slot → the constant it holds

    def rule(ins: Instruction, value: ca.SX, work: dict[int, ca.SX]) -> ca.SX:
        c = consts.get(ins.inputs[1], 0.0) if ins.op == ca.OP_ATAN2 else 0.0
        if ins.op == ca.OP_CONST:
            consts[ins.slot] = float(value)
        else:
            consts.pop(ins.slot, None)  # the slot is overwritten (its constant too)
        if 0 < c < math.inf:  # atan2(±inf, inf) = ±π/4
            return ca.atan(work[ins.inputs[0]] / work[ins.inputs[1]])
        return value

    rebuilt = rebuild(fn, rule)
    return fn if rebuilt is None else ca.Function(fn.name(), *rebuilt, fn.name_in(), fn.name_out())


def _paired_terms(system: SwimSystem, h: float) -> ca.Function | None:
    """:func:`~symfish.swim.paired_terms.paired_terms` of the system's time split for a step ``h`` (s), built once."""
    return system.built(("paired terms", float(h)), lambda: paired_terms(time_split(system).terms, h))


def _angle_addition(system: SwimSystem) -> AngleAddition | None:
    """:func:`~symfish.swim.stage_trig.angle_addition` of the system's split right-hand side, built once."""
    return system.built(("angle addition",), lambda: angle_addition(time_split(system).rhs))


def cached_terms(system: SwimSystem, method: str = "rk4") -> int:
    """How many time-only terms a step of ``method`` carries beside the state (0: none)."""
    return time_split(system).terms.size1_out(0) if method == "rk4" else 0
