"""What to swim: one frozen description, checked whole when it is made.

A :class:`SwimSpec` names the model and its compiled dynamics, the joint motion,
the joint drive (``mode``), the water, the servos, the heading controller,
whether the hydrodynamic coefficients are runtime parameters, the lean planar
path and the swim's metadata; :func:`symfish.swim.compose.compose_swim` builds
the right-hand side from it. A combination that has no meaning (servo data for
prescribed joints, the lean path on a 6-DOF base or with servo-driven joints, a
motion or water Function of the wrong shape) is refused here, with a
:class:`~symfish.infra.errors.SimulationError` naming the field, its value and what is
allowed, not inside the build.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.infra.errors import BadValue, SimulationError, SymfishError
from symfish.model.fish import FishModel
from symfish.swim.control import HeadingController
from symfish.swim.options import MODES
from symfish.swim.servo import ENVELOPES, ServoModel
from symfish.water.records import coefficient_names

__all__ = ["SwimSpec"]


@dataclass(frozen=True)
class SwimSpec:
    """A swim to build: ``model`` with its ``dynamics``, the joint ``motion`` and how it is driven.

    * ``motion``: a Function ``(t, p_wave) → (q_j, q̇_j, q̈_j)`` (s → rad, rad/s, rad/s²), e.g.
      :func:`symfish.swim.motion.wave_joint_motion`;
    * ``mode``: ``"prescribed"`` (the joints follow the motion exactly, the free base obeys the
      base rows of eq 3) or ``"torque"`` (every joint driven by a servo tracking the motion);
    * ``hydro``: the water, a Function ``(q, q̇[, c]) → Q`` (N, N·m); ``None`` is the model's
      own (:func:`symfish.water.hydro.build_hydro`; on a 6-DOF base its link wrenches). On a
      6-DOF base a caller's ``hydro`` is evaluated for the level fish at the origin, so it must
      be a still-water load;
    * ``servo``: torque mode only; ``None`` is the model file's servos;
    * ``controller``: the heading (and, on a 6-DOF base, depth) controller, or none;
    * ``coefficients``: the hydrodynamic coefficients are the last entries of ``p``
      (:mod:`symfish.swim.coefficients`; a caller's ``hydro`` then takes ``(q, q̇, c)``);
    * ``lean``: planar base, prescribed joints only: the base rows by one Newton–Euler pass
      (:mod:`symfish.swim.lean`), the same ODE to rounding;
    * ``family``, ``ramp_s`` (s) and ``frequency_index`` (the tail-beat frequency's position in
      ``p_wave``) tell the step chooser where a beat is (:mod:`symfish.swim.step_choice`).

    The base, planar ``(x, y, ψ)`` or 6-DOF, is the model's (:attr:`base`).
    """

    model: FishModel
    dynamics: Dynamics = field(repr=False)
    motion: ca.Function = field(repr=False)
    mode: str = "prescribed"
    hydro: ca.Function | None = field(default=None, repr=False)
    servo: ServoModel | None = None
    controller: HeadingController | None = None
    coefficients: bool = False
    lean: bool = False
    family: str = ""
    ramp_s: float = 0.0
    frequency_index: int | None = None

    def __post_init__(self) -> None:
        for checks in ((_types,), _CHECKS):  # the fields' types first: the other checks read them
            problems = [p for check in checks for p in check(self)]
            if problems:
                raise SimulationError(f"cannot build this swim of {getattr(self.model, 'name', '?')}", problems)

    @property
    def base(self) -> str:
        """The model's base: ``"planar"`` or ``"6dof"``."""
        return self.model.base

    @property
    def n_wave_params(self) -> int:
        """Entries of the motion's parameter vector."""
        return self.motion.size1_in(1)

    @property
    def servos(self) -> ServoModel:
        """The servos that drive the joints in torque mode (the model file's unless given)."""
        return self.servo or ServoModel.from_model(self.model)


def _types(s: SwimSpec) -> list[BadValue]:
    wanted = {"model": FishModel, "dynamics": Dynamics, "motion": ca.Function, "coefficients": bool, "lean": bool}
    return [
        BadValue(k, type(getattr(s, k)).__name__, f"a {t.__name__}")
        for k, t in wanted.items()
        if not isinstance(getattr(s, k), t)
    ]


def _mode(s: SwimSpec) -> list[BadValue]:
    return [] if s.mode in MODES else [BadValue("mode", s.mode, f"one of {MODES}")]


def _dynamics(s: SwimSpec) -> list[BadValue]:
    m, d = s.model, s.dynamics
    if (d.n_q, d.n_base) == (m.n_q, m.n_base):
        return []
    return [BadValue("dynamics", f"n_q = {d.n_q}, n_base = {d.n_base}", f"{m.name}'s: {m.n_q} and {m.n_base}")]


def _motion(s: SwimSpec) -> list[BadValue]:
    f, nj = s.motion, s.model.n_joints
    shape = f"{f.n_in()} inputs {[f.size_in(i) for i in range(f.n_in())]}, outputs"
    shape += f" {[f.size_out(i) for i in range(f.n_out())]}"
    fits = f.n_in() == 2 and f.size_in(0) == (1, 1) and f.size2_in(1) == 1 and f.n_out() == 3
    if fits and all(f.size_out(i) == (nj, 1) for i in range(3)):
        return []
    return [BadValue("motion", shape, f"(t (1), p_wave (n×1)) → (q_j, dq_j, ddq_j), each {nj}×1")]


def _hydro(s: SwimSpec) -> list[BadValue]:
    f = s.hydro
    if f is None:
        return []
    if not isinstance(f, ca.Function):
        return [BadValue("hydro", type(f).__name__, "a casadi Function (q, dq[, c]) → Q, or None")]
    nq = s.model.n_q
    sizes = [(nq, 1), (nq, 1)] + ([(len(coefficient_names(s.model)), 1)] if s.coefficients is True else [])
    if [f.size_in(i) for i in range(f.n_in())] == sizes and f.n_out() >= 1 and f.size_out(0) == (nq, 1):
        return []
    got = f"inputs {[f.size_in(i) for i in range(f.n_in())]}, first output {f.size_out(0) if f.n_out() else None}"
    return [BadValue("hydro", got, f"inputs {sizes} (q, dq{', c' if len(sizes) == 3 else ''}), output ({nq}, 1)")]


def _servo(s: SwimSpec) -> list[BadValue]:
    v = s.servo
    if v is None:
        return []
    if s.mode != "torque":
        return [BadValue("servo", "given", f"servos drive the joints in torque mode only (mode = {s.mode!r})")]
    if not isinstance(v, ServoModel):
        return [BadValue("servo", type(v).__name__, "a ServoModel or None")]
    nj, bad = s.model.n_joints, []
    for name in ("stall_torque_N_m", "no_load_speed_rad_s", "flat_fraction"):
        values = getattr(v, name)
        if len(values) != nj or not all(math.isfinite(x) and x > 0 for x in values):
            bad.append(BadValue(f"servo.{name}", values, f"{nj} positive numbers, one per joint"))
    if v.envelope not in ENVELOPES:
        bad.append(BadValue("servo.envelope", v.envelope, f"one of {ENVELOPES}"))
    return bad


def _controller(s: SwimSpec) -> list[BadValue]:
    c = s.controller
    if c is None:
        return []
    if not isinstance(c, HeadingController):
        return [BadValue("controller", type(c).__name__, "a HeadingController or None")]
    try:
        c.params(s.model.n_base)
    except SymfishError as e:
        return [BadValue(f"controller.{p.field}", p.value, p.allowed) for p in e.problems]
    return []


def _lean(s: SwimSpec) -> list[BadValue]:
    if not s.lean or (s.base == "planar" and s.mode == "prescribed"):
        return []
    return [BadValue("lean", True, f"a planar base in prescribed mode (this is {s.base}, {s.mode!r})")]


def _metadata(s: SwimSpec) -> list[BadValue]:
    bad = []
    if not (isinstance(s.ramp_s, int | float) and math.isfinite(s.ramp_s) and s.ramp_s >= 0):
        bad.append(BadValue("ramp_s", s.ramp_s, "a finite number ≥ 0 (s)"))
    i, nw = s.frequency_index, s.n_wave_params
    if i is not None and not (isinstance(i, int) and 0 <= i < nw):
        bad.append(BadValue("frequency_index", i, f"None or an index into the {nw} wave parameters"))
    return bad


#: the checks after the types', each of one field (or two that must agree)
_CHECKS = (_mode, _dynamics, _motion, _hydro, _servo, _controller, _lean, _metadata)
