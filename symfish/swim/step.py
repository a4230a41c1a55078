"""One integration step of a swim, and the step chosen from the model's stiffness.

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

Light links with large added mass sit on a servo whose damping
(≈ 0.26 N·m·s/rad for an HS-5646WP: back-EMF ``τ_stall/ω_noload`` plus the
loop's ``k_d``) is large for their inertia: the stiffest eigenvalue of
``∂f/∂x`` is ``≈ −S/I`` — −281 s⁻¹ for the paper fish, −951 s⁻¹ for
``fish_4link``, −2·10⁶ s⁻¹ for 2 cm, 10 g links; on its 6-DOF base
``paper_fish_3d`` measures 19 s⁻¹ prescribed and 1007 s⁻¹ servo-driven (its
2 cm, 70 g brackets), RK4 at a 1 ms bound either way. :func:`choose_step`
linearises the swim at representative states (at rest, and on the gait at
eight phases of a beat swimming at 0 and 1 body length per second) and takes
the largest RK4 step ``≤ dt_max`` (a divisor of the output interval) whose
one-step amplification ``R(hλ)``, for every eigenvalue λ of the Jacobian made
5 % stiffer than measured (along a 6 s paper-fish swim the stiffest mode
varied by 1 %), is at most 1 for a damped mode and at most ``exp(2 h Re λ)``
for a growing one (a straight-swimming fish is directionally unstable:
``∂f/∂x`` has eigenvalues of a few 1/s with positive real part). When that
step would be below both ``dt_max`` and a floor (``RK4_FLOOR_S`` for compiled swims,
``RK4_FLOOR_VM_S`` for interpreted ones) the swim uses CVODES instead.

Where that RK4 step is set by the stiffness (below the bound's own step) a
servo-driven swim takes the ``"rosw"`` step instead: the largest dividing the
output interval that is at most ``dt_max`` and ``ROSW_MAX_HL/|λ|max``, at least
``ROSW_FLOOR_S``, whose one-step matrix (the linearisations with the step's ``W``,
and with each drive switched about its saturation in ``W`` or in ``∂f/∂x``) grows
no mode faster than the swim, and whose *pilot* is accurate: a swim from rest over
the ramp and ``ROSW_PILOT_S`` more (uncompiled, :func:`symfish.swim.rosw.rosw_pilot_step`; :mod:`symfish.swim.pilot`)
at the step and at a quarter of it must end with centres of mass within
``ROSW_TOL_DISTANCE`` of the distance swum (plus ``ROSW_ATOL_L`` body lengths) and
servo works within ``ROSW_TOL_WORK`` (:func:`~symfish.swim.pilot.rosw_pilot_error`). The step is fixed for
the whole swim: the samples stay on their grid and the compiled swim is one kernel.
An RK4 step at its stability edge damps the stiff mode hardly at all
(``|R(hλ)| ≈ 0.9``), and the servo work, summed from τ q̇ at the steps,
suffers: the paper fish at 9.1 ms does 11 % less work than at 1 ms; ROS34PW2
at 10 ms is within 0.1 % (``benchmarks/README.md``). So an RK4 step with ``|hλ|max``
above ``RK4_PILOT_HL`` is held to the same pilot (RK4 at the step and at a quarter of it,
:func:`~symfish.swim.pilot.pilot_error`): at the bound's own step a failing pilot hands a servo-driven swim to
ROS34PW2 as a stiffness-limited step does, and an RK4 step (ROS34PW2 off or refused) is
shortened until its pilot passes (the paper fish under a 10 ms bound without ROS34PW2: 4.5 ms
instead of 9.1). A swim whose RK4 step is the bound's and resolves the stiffest mode (the 1 ms
default on every bundled fish) is integrated exactly as before, and no pilot runs.

The pilot's error, not ROS34PW2's embedded second-order estimate: a random 3-joint fish
(``tests/swim/test_rosw.py``'s seed 9) that hardly swims (6.5 cm in 5 s: its error is a slow
drift of the heading, 5.6 % of the distance at 10 ms) has a smaller embedded estimate at
6.25 ms (its 5 s swim 1.15 % off) than ``fish_4link`` at 10 ms (its 10 s swim 0.53 % off); the
pilot's errors order them as the swims do (≈ 1.1 % and 0.7 %; at 10 ms on the bundled fish's
1.1 Hz gait 0.05–0.7 %). The pilot runs 4 s past the ramp because that drift's share of the distance grows
with it (a pilot over the ramp and two beats accepted 5.9 ms for seed 9, where its 5 s swim is
0.96 % off).
It replaced a cap of 1/54 of a beat, which held the paper fish at 2.8 Hz (λ = 0.8 L) to
6.25 ms (its pilot accepts 10 ms) and let the 4-joint test fish swim 1.5 % off there (over
1.3 s; its pilot asks for 3.8 ms).

(A two-stage Rosenbrock-W step with the servo terms implicit was tried and
dropped: at 1 ms on ``fish_4link`` its distance was 0.4 % and its servo work
124 % off an RK4 reference. Its ``W`` lacked the gait's pull ``∂τ/∂t``: without
that column ROS34PW2 too swam the paper fish 11 % too far at 10 ms; with it, 0.06 %.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.rebuild import Instruction, rebuild
from symfish.infra.errors import BadValue, SimulationError
from symfish.swim.paired_terms import paired_terms
from symfish.swim.pilot import pilot_error, rosw_pilot_error
from symfish.swim.rosw import build_rosw_step, rosw_amplification, servo_jacobian
from symfish.swim.stage_trig import AngleAddition, angle_addition
from symfish.swim.swimmer import SwimSystem

__all__ = [
    "METHODS",
    "StepChoice",
    "build_step",
    "rk4_body",
    "cached_terms",
    "choose_step",
    "time_split",
    "TimeSplit",
    "linearisations",
    "RK4_FLOOR_S",
    "RK4_FLOOR_VM_S",
    "RK4_PILOT_HL",
    "RTOL",
    "ATOL",
]

METHODS = ("rk4", "rosw", "cvodes")
MARGIN = 1.05
#: Below this RK4 step (s) a compiled swim is integrated by CVODES instead ...
RK4_FLOOR_S = 1e-4
#: ... and an interpreted one (CasADi's virtual machine, far costlier per RK4 step).
RK4_FLOOR_VM_S = 1e-3
#: The Rosenbrock-W step's pilot and its tolerances are :mod:`symfish.swim.pilot`'s; its step is
#: also held to ``|hλ| ≤`` this: a stiffer fish's drives saturate and recover within a step, which a
#: step over the kink resolves poorly (a fish of 2 cm, 10 g links swam 32 % short at 5 ms, |hλ| =
#: 2600; a 4-joint random fish at |hλ| = 50 1.4 % short).
ROSW_MAX_HL = 20.0
#: ... and a step under this (s) is left to RK4 or CVODES.
ROSW_FLOOR_S = 1e-3
#: An RK4 step with ``|hλ|max`` above this is checked by the same pilot as ROS34PW2's (RK4 at the
#: step and a quarter of it, the same tolerances) and shortened until it passes; at or below it the
#: stiffest mode is resolved (``R(−1) = 0.375`` against ``e^{−1} = 0.368``) and no pilot runs. The
#: paper fish at 9.1 ms (``|hλ|`` 2.55, RK4's stability edge 2.79) does 12 % less servo work than
#: at 1 ms, at 5 ms (1.4) 0.2 %; ``fish_4link`` at 2.8 ms (2.64) 0.7 % (ORE cells, 2026-12-24).
RK4_PILOT_HL = 1.0
#: CVODES relative and absolute tolerances (state in m, rad, m/s, rad/s).
RTOL, ATOL = 1e-7, 1e-9


@dataclass(frozen=True)
class StepChoice:
    """The method (``"rk4"``/``"cvodes"``), step ``dt_s`` (s; CVODES: its bound), steps per
    output sample, and the stiffest eigenvalue magnitude of the linearised swim (1/s)."""

    method: str
    dt_s: float
    per_sample: int
    stiffness_per_s: float


def build_step(system: SwimSystem, h: float, method: str = "rk4") -> ca.Function:
    """``step(xa, p) → (xa_next, P)``: one RK4 step of length ``h`` (s); P the servo power at x (W).

    ``xa = (x, T)``: the state, then the terms of the right-hand side and the servo power that
    depend on time and the parameters alone (:func:`time_split`: the joint wave, and in a
    prescribed swim without a controller the joint angles' trigonometry, ``D(q₀)``'s factors and
    the rest of the chain's geometry). The step evaluates them at ``t + h/2`` (stages 2 and 3)
    and ``t + h`` and hands the latter on as the next step's ``T(t)``, so consecutive steps do not
    compute them twice (:func:`cached_terms` counts them; the compiled swim computes the first at
    its start). The arithmetic is the right-hand side's, regrouped.
    """
    if method == "rosw":
        return build_rosw_step(system, h)
    if method != "rk4":
        raise SimulationError(f"no fixed step for method {method!r}; the fixed steps are 'rk4' and 'rosw'")
    split, nx = time_split(system), system.n_x
    xa, p = ca.SX.sym("x", nx + split.terms.size1_out(0)), ca.SX.sym("p", system.n_p)
    pair = _paired_terms(system, h)
    T2, T4 = pair(xa[0], p) if pair is not None else (split.terms(xa[0] + h / 2, p), split.terms(xa[0] + h, p))
    xp = rk4_body(system, h)(xa, p, T2, T4)
    return ca.Function("rk4_step", [xa, p], [ca.cse(xp)], ["x", "p"], ["xp"])


def rk4_body(system: SwimSystem, h: float) -> ca.Function:
    """:func:`build_step`'s RK4 step with its time terms at ``t + h/2`` and ``t + h`` as inputs:
    ``rk4_body(xa, p, T2, T4) → (xa_next, P)`` (a caller may compute them another way). Stages 2–4
    take the sin/cos of the state's angles from the start's by angle addition
    (:mod:`symfish.swim.stage_trig`): the same step to rounding, no sin/cos of a state entry after
    stage 1 (those of other terms, and ``atan2``, stay calls)."""
    split, nx = time_split(system), system.n_x
    nT = split.terms.size1_out(0)
    xa, p = ca.SX.sym("x", nx + nT), ca.SX.sym("p", system.n_p)
    T2, T4 = ca.SX.sym("T2", nT), ca.SX.sym("T4", nT)
    x, T1 = xa[:nx], xa[nx:]
    k1, power = split.rhs(x, p, T1)
    turn = _angle_addition(system)
    if turn is None:
        k2 = split.rhs(x + h / 2 * k1, p, T2)[0]
        k3 = split.rhs(x + h / 2 * k2, p, T2)[0]
        k4 = split.rhs(x + h * k3, p, T4)[0]
    else:
        a = list(turn.angles)
        s, c = ca.sin(x[a]), ca.cos(x[a])  # stage 1's own (one sincos each once merged)
        k2 = turn.turned(x + h / 2 * k1, p, T2, s, c, h / 2 * k1[a])[0]
        k3 = turn.turned(x + h / 2 * k2, p, T2, s, c, h / 2 * k2[a])[0]
        k4 = turn.turned(x + h * k3, p, T4, s, c, h * k3[a])[0]
    xn = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("rk4_body", [xa, p, T2, T4], [ca.cse(ca.vertcat(xn, T4, power))], ["x", "p", "T2", "T4"], ["xp"])


@dataclass(frozen=True)
class TimeSplit:
    """A swim's right-hand side split by what its terms depend on: ``terms(t, p) → T`` (every
    largest subexpression of ``ẋ`` and the servo power of ``t`` and ``p`` alone) and
    ``rhs(x, p, T) → (ẋ, P)``, the rest; ``rhs(x, p, terms(x[0], p))`` is ``(ẋ, P)`` at x."""

    terms: ca.Function
    rhs: ca.Function


def time_split(system: SwimSystem) -> TimeSplit:
    """The :class:`TimeSplit` of ``system`` (``casadi.extract_parametric``), built once per system."""
    key = ("time split",)
    if key not in system.integrators:
        fns, x, p = system.functions, ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
        both = ca.cse(ca.vertcat(fns["rhs"](x, p), fns["power"](x, p)))  # one graph: shared terms once
        rest, symbols, values = ca.extract_parametric(both, ca.vertcat(x[0], p))
        T = ca.vertcat(*symbols) if symbols else ca.SX(0, 1)
        t = ca.SX.sym("t")
        terms = ca.substitute([ca.vertcat(*values) if values else ca.SX(0, 1)], [x[0]], [t])[0]
        nx = system.n_x
        system.integrators[key] = TimeSplit(
            _atan_of_ratio(ca.Function("swim_time_split", [t, p], [terms], ["t", "p"], ["T"])),
            ca.Function("swim_rhs_split", [x, p, T], [rest[:nx], rest[nx]], ["x", "p", "T"], ["xdot", "P"]),
        )
    return system.integrators[key]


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
    key = ("paired terms", float(h))
    if key not in system.integrators:
        system.integrators[key] = paired_terms(time_split(system).terms, h)
    return system.integrators[key]


def _angle_addition(system: SwimSystem) -> AngleAddition | None:
    """:func:`~symfish.swim.stage_trig.angle_addition` of the system's split right-hand side, built once."""
    key = ("angle addition",)
    if key not in system.integrators:
        system.integrators[key] = angle_addition(time_split(system).rhs)
    return system.integrators[key]


def cached_terms(system: SwimSystem, method: str = "rk4") -> int:
    """How many time-only terms a step of ``method`` carries beside the state (0: none)."""
    return time_split(system).terms.size1_out(0) if method == "rk4" else 0


def _rk4_growth(eig: np.ndarray, h: float) -> np.ndarray:
    """``|R(hλ)|`` of RK4 for each eigenvalue λ of J (its one-step matrix's spectrum)."""
    z = h * eig
    return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4))))


def _stable(eigs: list[np.ndarray], h: float) -> bool:
    """Every mode, made 5 % stiffer, grows per step at most as its own exp(2 h Re λ) (≤ 1 if damped)."""
    for eig in eigs:
        allowed = np.maximum(1.0, np.exp(2 * h * MARGIN * eig.real))
        if not np.all(_rk4_growth(MARGIN * eig, h) <= allowed + 1e-9):
            return False
    return True


def linearisations(system: SwimSystem, p: np.ndarray) -> list[np.ndarray]:
    """``∂f/∂x`` at the representative states (module docstring)."""
    jac = _jacobian(system)
    return [np.asarray(jac(x, p)) for x in _states(system, p)]


def _states(system: SwimSystem, p: np.ndarray) -> list[np.ndarray]:
    """At rest, and on the gait at eight phases of a beat swimming at 0 and 1 L/s."""
    fns, nb = system.functions, system.n_base
    T = 1.0 / max(_frequency_hint(system, p), 0.1)
    states = [np.asarray(fns["initial"](np.zeros(nb), p)).ravel()]
    for u in (0.0, system.body_length_m):
        for k in range(8):
            t = system.ramp_s + 2 * T + k * T / 8
            states.append(np.asarray(fns["probe"](t, np.zeros(nb), u, p)).ravel())
    return states


def _jacobian(system: SwimSystem) -> ca.Function:
    """``∂f/∂x (x, p)``, built once per system (kept with its integrators)."""
    key = ("jacobian",)
    if key not in system.integrators:
        x, p = ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
        J = ca.jacobian(system.functions["rhs"](x, p), x)
        system.integrators[key] = ca.Function("swim_jacobian", [x, p], [J])
    return system.integrators[key]


def _frequency_hint(system: SwimSystem, p: np.ndarray) -> float:
    """The gait's tail-beat frequency (Hz) when its wave has an ``f`` parameter, else 1."""
    i = system.frequency_index
    return float(p[i]) if i is not None and np.isfinite(p[i]) and p[i] > 0 else 1.0


def choose_step(
    system: SwimSystem,
    p: np.ndarray,
    dt_max_s: float,
    output_dt_s: float,
    floor_s: float = RK4_FLOOR_S,
    rosw: bool = True,
) -> StepChoice:
    """The method and step for a swim: RK4 at the largest stable step ``≤ dt_max_s`` dividing
    ``output_dt_s``, or CVODES (step bounded by ``dt_max_s``) when that step is below both
    ``dt_max_s`` and ``floor_s``.
    """
    if not (math.isfinite(dt_max_s) and dt_max_s > 0 and math.isfinite(output_dt_s) and output_dt_s > 0):
        raise SimulationError(
            "the step bound and output interval must be positive",
            [BadValue("dt_s", dt_max_s, "> 0 (s)"), BadValue("output_dt_s", output_dt_s, "> 0 (s)")],
        )
    p = np.asarray(p, dtype=float)
    key = ("step", p.tobytes(), float(dt_max_s), float(output_dt_s), float(floor_s), rosw)
    if key not in system.integrators:
        system.integrators[key] = _choose(system, p, dt_max_s, output_dt_s, floor_s, rosw)
    return system.integrators[key]


def _choose(
    system: SwimSystem, p: np.ndarray, dt_max_s: float, output_dt_s: float, floor_s: float, rosw_ok: bool
) -> StepChoice:
    lins = linearisations(system, p)
    if not all(np.isfinite(J).all() for J in lins):
        raise SimulationError(
            f"{system.model_name} ({system.family or 'this gait'}): the swim's "
            "right-hand side is not finite on the gait; check the gait parameters"
        )
    eigs = [np.linalg.eigvals(J) for J in lins]
    stiff = max(float(np.abs(e).max()) for e in eigs)
    k0 = max(1, math.ceil(output_dt_s / dt_max_s - 1e-9))
    floor = min(floor_s, output_dt_s / k0)

    def stable(h: float) -> bool:
        return _stable(eigs, h)

    rk4 = _largest(stable, k0, output_dt_s, floor)
    # RK4 at the bound's own step, if it is stable there: its pilot's error (0 where no pilot is needed)
    rk4_err = _rk4_error(system, p, output_dt_s / k0, output_dt_s, stiff) if rk4 == k0 else math.inf
    if rosw_ok and "stiff" in system.functions and rk4_err > 1.0:
        pairs = _rosw_pairs(system, p, lins)
        grow = [max(0.0, float(np.linalg.eigvals(J).real.max())) for J, _W in pairs]
        kw = max(k0, math.ceil(output_dt_s * stiff / ROSW_MAX_HL - 1e-9))
        rosw_floor = min(max(floor, ROSW_FLOOR_S), output_dt_s / k0)
        rosw = _largest(lambda h: _rosw_stable(pairs, grow, h), kw, output_dt_s, rosw_floor)
        while rosw is not None:
            err = rosw_pilot_error(system, p, output_dt_s / rosw, output_dt_s)
            if err <= 1.0:
                return StepChoice("rosw", output_dt_s / rosw, rosw, stiff)
            # the pilot's error ∝ h³: the step that would meet it (then the next stable one)
            k = max(rosw + 1, math.ceil(rosw * min(err, 1e3) ** (1 / 3) - 1e-9)) if math.isfinite(err) else 2 * rosw
            rosw = _largest(lambda h: _rosw_stable(pairs, grow, h), k, output_dt_s, rosw_floor)
    if rk4 is not None and rk4 > k0:
        rk4_err = _rk4_error(system, p, output_dt_s / rk4, output_dt_s, stiff)
    while rk4 is not None:  # the largest stable step whose pilot is accurate (its error ∝ h⁴)
        if rk4_err <= 1.0:
            return StepChoice("rk4", output_dt_s / rk4, rk4, stiff)
        e = min(rk4_err, 1e4)
        k = max(rk4 + 1, math.ceil(rk4 * e**0.25 - 1e-9)) if math.isfinite(rk4_err) else 2 * rk4
        rk4 = _largest(stable, k, output_dt_s, floor)
        if rk4 is not None:
            rk4_err = _rk4_error(system, p, output_dt_s / rk4, output_dt_s, stiff)
    return StepChoice("cvodes", output_dt_s / k0, k0, stiff)


def _rk4_error(system: SwimSystem, p: np.ndarray, h: float, output_dt_s: float, stiff: float) -> float:
    """RK4's :func:`~symfish.swim.pilot.pilot_error` at ``h`` (s), or 0 where ``|hλ|max ≤ RK4_PILOT_HL``."""
    return 0.0 if h * stiff <= RK4_PILOT_HL else pilot_error(system, p, h, output_dt_s, "rk4")


def _largest(stable, k: int, output_dt_s: float, floor: float) -> int | None:  # noqa: ANN001
    """The fewest steps per sample (from k) whose step ``stable(h)`` accepts, down to ``floor`` (s)."""
    while output_dt_s / k >= floor * (1 - 1e-9):
        if stable(output_dt_s / k):
            return k
        k += 1 if k < 64 else k // 8
    return None


def _rosw_pairs(system: SwimSystem, p: np.ndarray, lins: list[np.ndarray]) -> list[tuple]:
    """(∂f/∂x, W) at each representative state, and with the drives' saturation switched in the
    step's ``W`` or in ``∂f/∂x`` (a drive that saturates or recovers within a step)."""
    pairs = []
    for x, J in zip(_states(system, p), lins, strict=True):
        W, W2 = servo_jacobian(system, x, p), servo_jacobian(system, x, p, other=True)
        pairs += [(J, W), (J, W2), (J - W + W2, W)]
    return pairs


def _rosw_stable(pairs: list[tuple], grow: list[float], h: float) -> bool:
    """ROS34PW2 with the servo-loop ``W``, every mode made 5 % stiffer: its one-step matrix's
    spectral radius at most ``exp(2 h Re λ_max)`` (≤ 1 when every mode is damped)."""
    for (J, W), g in zip(pairs, grow, strict=True):
        rho = float(np.abs(np.linalg.eigvals(rosw_amplification(J, W, MARGIN * h))).max())
        if not (np.isfinite(rho) and rho <= math.exp(2 * h * MARGIN * g) + 1e-9):
            return False
    return True
