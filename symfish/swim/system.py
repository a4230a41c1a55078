"""The free-swimming fish as an ODE ``ẋ = f(x, p)``: prescribed joints or servo-driven.

State ``x = (t, base or full coordinates, their speeds, controller states)``,
parameters ``p = (wave parameters, controller parameters)``. Two modes:

* ``"prescribed"``: the joints follow the gait exactly; the base (free, no
  actuator) obeys the base rows of eq 3,
  ``D_bb q̈_b = Q_b − D_bj q̈_j − bias_b`` (``Q`` = :mod:`symfish.water.hydro`), and
  the joint torques follow from the joint rows,
  ``τ = D_jb q̈_b + D_jj q̈_j + bias_j − Q_j``;
* ``"torque"``: every joint is driven by a position-controlled DC servo
  (:class:`ServoModel`) tracking the gait, its torque saturated by the
  torque–speed envelope; all of eq 3 is integrated, ``D q̈ = Q + (0, τ) − bias``.

Outputs per sample: ``t`` (s), ``q``, ``dq`` (m, rad; m/s, rad/s), joint
torques ``tau`` (N·m), hydrodynamic generalised forces ``Q`` (N, N·m), servo
power ``Σ τ q̇_j`` (W), water power ``Qᵀ q̇`` (W), centre of mass of the rigid
fish ``com`` (m: x y for a planar fish, x y z on a 6-DOF base), tail tip
``tip`` (m, the same columns) and heading offset ``delta`` (rad, 0 without a
controller).

The base may be planar ``(x, y, ψ)`` or 6-DOF ``(x, y, z, ψ, θ, φ)`` (Z-Y-X
Euler angles): one code path, the model's derived dynamics carrying
hydrostatics (weight at the COMs, buoyancy at the centres of buoyancy) and
:mod:`symfish.water.hydro` the 3-D water loads. The Euler angles are singular at
pitch ±90°; :mod:`symfish.swim.simulate` refuses a swim that comes near it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.compile.functions import Dynamics
from symfish.infra.errors import SimulationError
from symfish.model import FishModel
from symfish.swim.base6 import euler_map
from symfish.swim.coefficients import CoefficientLoads, coefficient_loads, coefficient_names, default_coefficients
from symfish.swim.control import HeadingController, climb_angle, control_sizes, steer
from symfish.swim.ldl import ldl_factor, ldl_solve, spd_solve
from symfish.swim.lean import lean_planar_rhs
from symfish.swim.options import MODES
from symfish.swim.servo_loop import servo_loop
from symfish.water.hydro import build_hydro, build_link_water

__all__ = [
    "ServoModel",
    "SwimSystem",
    "build_swim",
    "fish_com",
    "position_rows",
    "spd_solve",
    "ldl_factor",
    "ldl_solve",
    "MODES",
]


@dataclass(frozen=True)
class ServoModel:
    """Position-controlled DC-motor servos, one per joint.

    The servo's position loop asks ``τ_cmd = kp (q_ref − q) + kd (q̇_ref − q̇)``
    (N·m/rad, N·m·s/rad). ``envelope`` picks how the motor limits it:

    * ``"dc"`` (default): the DC-motor line with a saturated drive
      ``u = clip(τ_cmd/τ_stall, −1, 1)``: ``τ = τ_stall (u − q̇/ω_noload)``. When
      driving (τ q̇ ≥ 0) this is exactly the envelope
      ``|τ| ≤ τ_stall (1 − |q̇|/ω_noload)``; back-EMF brakes a joint that water
      or the other links push past ω_noload, so ``|q̇| ≲ ω_noload`` holds;
    * ``"envelope"``: the symmetric envelope as a hard clip
      ``|τ| ≤ τ_stall · max(0, 1 − |q̇|/ω_noload)`` (no braking beyond it);
    * ``"flat"``: ``"dc"`` plus the flat limit ``|τ| ≤ fraction · τ_stall``.
    """

    stall_torque_N_m: tuple[float, ...]
    no_load_speed_rad_s: tuple[float, ...]
    flat_fraction: tuple[float, ...]
    kp_N_m_rad: float = 12.0
    kd_N_m_s_rad: float = 0.05
    envelope: str = "dc"

    @staticmethod
    def from_model(model: FishModel, **overrides: float | str) -> ServoModel:
        """Servo data of every joint from the model file; gains may be overridden."""
        js = model.joints
        return ServoModel(
            tuple(j.servo.stall_torque_N_m for j in js),
            tuple(j.servo.no_load_speed_rad_s for j in js),
            tuple(j.servo.torque_limit_fraction for j in js),
            **overrides,
        )  # type: ignore[arg-type]

    def torque(self, e: ca.SX, de: ca.SX, dq: ca.SX) -> ca.SX:
        """Motor torques (N·m) for tracking errors e (rad), de (rad/s) at joint speeds dq."""
        out = []
        for i in range(dq.numel()):
            ts, w = self.stall_torque_N_m[i], self.no_load_speed_rad_s[i]
            cmd = self.kp_N_m_rad * e[i] + self.kd_N_m_s_rad * de[i]
            if self.envelope == "envelope":
                tmax = ts * ca.fmax(0, 1 - ca.fabs(dq[i]) / w)
                out.append(ca.fmin(ca.fmax(cmd, -tmax), tmax))
                continue
            tau = ts * (ca.fmin(ca.fmax(cmd / ts, -1), 1) - dq[i] / w)
            if self.envelope == "flat":
                lim = self.flat_fraction[i] * ts
                tau = ca.fmin(ca.fmax(tau, -lim), lim)
            out.append(tau)
        return ca.vertcat(*out)


@dataclass(frozen=True)
class SwimSystem:
    """A built swimmer: ``rhs(x, p) → ẋ``, ``output(x, p) → y``, ``initial(pose, p) → x0``.

    State ``x``: ``(t, q_b, q̇_b, c)`` when prescribed, ``(t, q, q̇, c)`` when
    servo-driven, ``c`` the controller states (:mod:`symfish.swim.control`);
    ``p = (wave parameters, controller parameters)``. ``output_slices`` name
    the rows of ``y`` (module docstring). ``integrators`` caches the compiled
    swims built by :func:`symfish.swim.simulate.build_integrator`. ``family``
    (the wave family simulated), ``ramp_s`` (its smooth start, s),
    ``body_length_m`` and ``frequency_index`` (the position of the tail-beat
    frequency in ``p``, if any) tell :func:`symfish.swim.step.choose_step`
    where a beat is; ``functions`` also holds ``power`` (servo power, W) and
    ``probe`` (a state on the gait at time t, swimming at a given speed), and
    for a prescribed 6-DOF swim without a controller ``time_terms(t, p) → T``
    (the terms of time alone: joint motion, ``D(q₀)`` factors),
    ``rhs_cached(x, p, T)`` and ``power_cached(x, p, T)``, which an RK4
    step uses to hand ``T`` on (:func:`symfish.swim.step.build_step`).
    """

    model_name: str
    mode: str
    n_q: int
    n_base: int
    n_wave_params: int
    controller: HeadingController | None
    output_slices: dict[str, slice]
    functions: dict[str, ca.Function] = field(repr=False)
    integrators: dict[tuple, ca.Function] = field(default_factory=dict, repr=False, compare=False)
    family: str = ""
    ramp_s: float = 0.0
    body_length_m: float = 1.0
    frequency_index: int | None = None
    coefficient_names: tuple[str, ...] = ()
    default_coefficients: tuple[float, ...] = ()

    @property
    def n_x(self) -> int:
        """State size (time included)."""
        return self.functions["rhs"].size1_in(0)

    @property
    def n_p(self) -> int:
        """Parameter vector size (wave + controller)."""
        return self.functions["rhs"].size1_in(1)

    def params(
        self, wave_params: np.ndarray | list[float], coefficients: np.ndarray | list[float] | None = None
    ) -> np.ndarray:
        """The full parameter vector: wave parameters, the controller's, then the hydrodynamic coefficients.

        ``coefficients`` (:attr:`coefficient_names` order) default to the model file's;
        only a system built with ``coefficients=True`` has them.
        """
        wp = np.asarray(wave_params, dtype=float).ravel()
        if wp.size != self.n_wave_params:
            raise SimulationError(f"expected {self.n_wave_params} wave parameters, got {wp.size}")
        extra = self.controller.params(self.n_base) if self.controller else []
        coef = self.default_coefficients if coefficients is None else np.asarray(coefficients, dtype=float).ravel()
        if len(coef) != len(self.coefficient_names):
            raise SimulationError(
                f"expected {len(self.coefficient_names)} coefficients {self.coefficient_names}, got {len(coef)}"
            )
        return np.concatenate([wp, np.asarray(extra, dtype=float), np.asarray(coef, dtype=float)])


def position_rows(model: FishModel) -> int:
    """Rows of a position output: 2 (x, y) for a planar fish, 3 (x, y, z) on a 6-DOF base."""
    return 2 if model.base == "planar" else 3


def fish_com(model: FishModel, com: ca.SX) -> ca.SX:
    """Centre of mass (m) of the rigid fish from the per-link COM columns (3×(n+1)):
    (x, y) for a planar fish, (x, y, z) on a 6-DOF base."""
    masses = np.array([link.mass_kg for link in model.links])
    return (com[: position_rows(model), :] @ ca.DM(masses)) / masses.sum()


def build_swim(
    model: FishModel,
    dyn: Dynamics,
    motion: ca.Function,
    *,
    mode: str = "prescribed",
    hydro: ca.Function | None = None,
    servo: ServoModel | None = None,
    controller: HeadingController | None = None,
    family: str = "",
    ramp_s: float = 0.0,
    frequency_index: int | None = None,
    coefficients: bool = False,
    lean: bool = False,
) -> SwimSystem:
    """Assemble the swimmer's ODE from compiled dynamics, hydrodynamics and a joint motion.

    ``motion`` is any Function ``(t, p_wave) → (q_j, dq_j, ddq_j)`` (e.g.
    :func:`symfish.swim.motion.wave_joint_motion`); ``hydro`` defaults to
    :func:`symfish.water.hydro.build_hydro`; ``servo`` (torque mode) to the model's.
    With ``coefficients`` the hydrodynamic coefficients are the last entries of
    ``p`` (:mod:`symfish.swim.coefficients`; ``hydro`` then takes ``(q, dq, c)``).
    On a 6-DOF base ``hydro`` is evaluated for the level fish at the origin
    (:mod:`symfish.swim.base6`), so it must be a still-water load: unchanged
    when the whole fish is moved or turned (no currents, no depth dependence).
    ``lean`` (planar base, prescribed mode): the base rows from ``D_bb`` and one
    Newton–Euler pass (:func:`symfish.swim.lean.lean_planar_rhs`), a third of the operations
    (srl_tendon_fish with coefficients: 3 024 instead of 9 548 in ``rhs``); the
    same ODE to rounding (~1e-15), not bit for bit with the default form.
    """
    if mode not in MODES:
        raise SimulationError(f"unknown swim mode {mode!r}; choose one of {MODES}")
    own_water = hydro is None
    hydro = hydro if hydro is not None else build_hydro(model, dyn, coefficients=coefficients)
    loads = coefficient_loads(model, dyn, hydro) if coefficients else None
    nco = len(coefficient_names(model)) if coefficients else 0
    servo = servo or ServoModel.from_model(model)
    nq, nb = dyn.n_q, dyn.n_base
    nw = motion.size1_in(1)
    nc, npc = control_sizes(nb) if controller else (0, 0)
    nqs = nb if mode == "prescribed" else nq
    x, p = ca.SX.sym("x", 1 + 2 * nqs + nc), ca.SX.sym("p", nw + npc + nco)
    coef = p[nw + npc :]
    t, qs, dqs, c = x[0], x[1 : 1 + nqs], x[1 + nqs : 1 + 2 * nqs], x[1 + 2 * nqs :]
    qw, dqw, ddqw = motion(t, p[:nw])
    if controller:  # heading (and on a 6-DOF base depth) offsets on the wave (symfish.swim.control)
        q_guess = ca.vertcat(qs[:nb], qw) if mode == "prescribed" else qs
        com_now = fish_com(model, dyn.link_poses(q_guess)[2])
        dq_guess = ca.vertcat(dqs[:nb], dqw) if mode == "prescribed" else dqs
        com_rate = None if nb == 3 else _com_rate(model, dyn)(q_guess, dq_guess)  # depth: the COM's climb
        cdot, (o0, o1, o2), d0 = steer(controller, model, c, com_now, qs[:nb], com_rate, p[nw : nw + npc])
        qw, dqw, ddqw = qw - o0, dqw - o1, ddqw - o2
    else:
        cdot, d0 = ca.SX(0, 1), ca.SX(0)
    terms = T = None
    if mode == "prescribed" and controller is None and nb == 6:  # joint terms of (t, p) alone: cached
        terms = ca.vertcat(qw, dqw, ddqw, _joint_terms(dyn, loads, coef, qw))
        T = ca.SX.sym("T", terms.numel())
        nj = nq - nb
        qw, dqw, ddqw = T[:nj], T[nj : 2 * nj], T[2 * nj : 3 * nj]
    if mode == "prescribed":
        q, dq = ca.vertcat(qs, qw), ca.vertcat(dqs, dqw)
    else:
        q, dq = qs, dqs
    if lean and mode == "prescribed" and nb == 3:
        tau, ddqs, Q = lean_planar_rhs(dyn, hydro, loads, coef, q, dq, ddqw)
    elif nb == 6:
        water = _Water(hydro, build_link_water(model, coefficients=coefficients) if own_water else None, loads)
        tau, ddqs, Q = _level_frame_rhs(
            dyn, water, coef, mode, servo, q, dq, qw, dqw, ddqw, None if T is None else T[3 * (nq - nb) :]
        )
    else:
        D, bias, Q = loads(q, dq, coef) if loads else (dyn.mass_matrix(q), dyn.bias(q, dq), hydro(q, dq))
        if mode == "prescribed":
            ddqb = spd_solve(D[:nb, :nb], Q[:nb] - D[:nb, nb:] @ ddqw - bias[:nb])
            tau = D[nb:, :nb] @ ddqb + D[nb:, nb:] @ ddqw + bias[nb:] - Q[nb:]
            ddqs = ddqb
        else:
            tau = servo.torque(qw - q[nb:], dqw - dq[nb:], dq[nb:])
            ddqs = spd_solve(D, Q + ca.vertcat(ca.SX.zeros(nb), tau) - bias)
    xdot = ca.vertcat(1, dqs, ddqs, cdot)
    stiff = (
        servo_loop(dyn, loads, coef, t, q, dqs, tau, nb, servo.kp_N_m_rad, servo.kd_N_m_s_rad)
        if mode == "torque"
        else None
    )
    _o, rot, com_links, centre = dyn.link_poses(q)
    tail = model.links[-1].length_m / 2
    rows = position_rows(model)
    tip = centre[:rows, -1] - rot[:rows, 3 * (len(model.links) - 1)] * tail
    parts = {
        "t": t,
        "q": q,
        "dq": dq,
        "tau": tau,
        "Q": Q,
        "servo_power": ca.dot(tau, dq[nb:]),
        "water_power": ca.dot(Q, dq),
        "com": fish_com(model, com_links),
        "tip": tip,
        "delta": d0,
    }
    slices, start = {}, 0
    for k, v in parts.items():
        slices[k] = slice(start, start + v.numel())
        start += v.numel()
    y, power = ca.vertcat(*parts.values()), parts["servo_power"]
    cache = {}
    if T is not None:
        cache = {
            "time_terms": ca.Function("swim_time_terms", [t, p], [terms], ["t", "p"], ["T"]),
            "rhs_cached": ca.Function("swim_rhs_cached", [x, p, T], [xdot], ["x", "p", "T"], ["xdot"]),
            "power_cached": ca.Function("swim_power_cached", [x, p, T], [power], ["x", "p", "T"], ["P"]),
        }
        xdot, y, power = (ca.substitute(e, T, terms) for e in (xdot, y, power))
    pose, u = ca.SX.sym("pose", nb), ca.SX.sym("u")
    x0 = _initial(model, dyn, motion, mode, controller, pose, p, nw, 0, 0, loads)
    xt = _initial(model, dyn, motion, mode, controller, pose, p, nw, t, u, loads)
    fns = {
        "rhs": ca.Function("swim_rhs", [x, p], [xdot], ["x", "p"], ["xdot"]),
        "output": ca.Function("swim_output", [x, p], [y], ["x", "p"], ["y"]),
        "initial": ca.Function("swim_initial", [pose, p], [x0], ["pose", "p"], ["x0"]),
        "probe": ca.Function("swim_probe", [t, pose, u, p], [xt], ["t", "pose", "u", "p"], ["x"]),
        "power": ca.Function("swim_power", [x, p], [power], ["x", "p"], ["P"]),
        **cache,
    }
    if stiff is not None:
        fns["stiff"] = ca.Function(
            "swim_servo_loop", [x, p], list(stiff), ["x", "p"], ["M_v", "k_q", "k_v", "tau_t", "k_q_alt", "k_v_alt"]
        )
    return SwimSystem(
        model.name,
        mode,
        nq,
        nb,
        nw,
        controller,
        slices,
        fns,
        family=family,
        ramp_s=ramp_s,
        body_length_m=model.body_length_m,
        frequency_index=frequency_index,
        coefficient_names=coefficient_names(model) if coefficients else (),
        default_coefficients=tuple(default_coefficients(model)) if coefficients else (),
    )


def _joint_terms(dyn: Dynamics, loads: CoefficientLoads | None, coef: ca.SX, qj: ca.SX) -> ca.SX:
    """The prescribed 6-DOF swim's terms of the joint angles alone: ``D(q₀)``'s base block as
    its LDLᵀ factors (L below the diagonal by rows, then d) and the joint-base block ``D_jb`` (by columns)."""
    q0 = ca.vertcat(ca.SX.zeros(6), qj)
    D0 = loads.mass_matrix(q0, coef) if loads else dyn.mass_matrix(q0)
    Lm, d = ldl_factor(D0[:6, :6])
    return ca.vertcat(*[Lm[i][j] for i in range(6) for j in range(i)], *d, ca.vec(D0[6:, :6]))


def _unpack_joint_terms(terms: ca.SX, nj: int) -> tuple[list[list], list, ca.SX]:
    """:func:`_joint_terms`' vector back to (L, d, D_jb)."""
    Lm: list[list] = [[None] * 6 for _ in range(6)]
    k = 0
    for i in range(6):
        for j in range(i):
            Lm[i][j], k = terms[k], k + 1
    return Lm, [terms[k + i] for i in range(6)], ca.reshape(terms[k + 6 : k + 6 + 6 * nj], nj, 6)


def _level_frame_rhs(
    dyn: Dynamics,
    water: _Water,
    coef: ca.SX,
    mode: str,
    servo: ServoModel,
    q: ca.SX,
    dq: ca.SX,
    qw: ca.SX,
    dqw: ca.SX,
    ddqw: ca.SX,
    joint_terms: ca.SX | None = None,
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(τ, base or full q̈, Q) of a 6-DOF swim, its loads in the head's own frame.

    :mod:`symfish.swim.base6`: with ``u = G q̇`` the equations are
    ``D(q₀) u̇ + b(q_j, u, Rᵀe_z) = Q(q₀, u) + (0, τ)``, ``b`` the head-frame
    recursive Newton–Euler bias (``inverse_dynamics_body``: gravity and buoyancy
    along the head frame's up), and ``q̈ = G⁻¹ (u̇ − Ġ q̇)``. The model's own
    water (``water.links``) enters that pass as each link's wrench in its frame,
    from the twists of the same pass (:func:`symfish.water.hydro.build_link_water`);
    a caller's ``hydro`` Function enters as ``Q(q₀, u)``. ``D(q₀)`` and the
    RNEA's joint transforms depend on the joint angles alone. Servo-driven joints take ``u̇`` from
    the articulated-body algorithm (``forward_dynamics_body``, O(n), no ``D(q₀)``; with runtime
    coefficients, which blend D, ``D(q₀)`` is factorised). Prescribed joints
    need only the base block of ``D(q₀)``: ``D_bj q̈_j + b`` is one head-frame
    pass at ``u̇ = (0, q̈_j)``.
    """
    nb, loads = 6, water.loads
    G = euler_map(q[:nb], q.numel() - nb)
    q0, u0, up = ca.vertcat(ca.SX.zeros(nb), q[nb:]), G.apply(dq), G.R[2, :].T
    Q0 = loads.hydro(q0, u0, coef) if loads else water.hydro(q0, u0)  # the outputs' Q; the links' below
    none = ca.SX.zeros(6, q.numel() - nb + 1)

    def rnea(du: ca.SX, w: ca.SX) -> tuple[ca.SX, ca.SX]:
        if loads:
            return loads.body_dynamics(q[nb:], u0, du, up, w, coef)
        return dyn.inverse_dynamics_body(q[nb:], u0, du, up, w)

    def bias(du: ca.SX) -> ca.SX:
        """``D(q₀) du + b − Q`` (in ``u``'s order) for ``du = (0, q̈_j)`` or 0."""
        if water.links is None:
            return rnea(du, none)[0] - Q0
        w = water.links(rnea(du, none)[1], coef) if loads else water.links(rnea(du, none)[1])
        return rnea(du, w)[0]

    if mode == "prescribed":
        nj = q.numel() - nb
        if joint_terms is None:
            joint_terms = _joint_terms(dyn, loads, coef, q[nb:])
        Lm, d, D_jb = _unpack_joint_terms(joint_terms, nj)
        rn = bias(ca.vertcat(ca.SX.zeros(nb), ddqw))  # (D_bj q̈_j + b_b − Q_b, D_jj q̈_j + b_j − Q_j)
        ab = ldl_solve(Lm, d, -rn[:nb])  # u̇ of the head
        tau = D_jb @ ab + rn[nb:]
        return tau, G.inverse(ca.vertcat(ab, ddqw) - G.rate(dq))[:nb], G.transpose(Q0)
    tau = servo.torque(qw - q[nb:], dqw - dq[nb:], dq[nb:])
    if loads:  # runtime coefficients blend D: factorise it
        D0 = loads.mass_matrix(q0, coef)
        a = spd_solve(D0, ca.vertcat(ca.SX.zeros(nb), tau) - bias(ca.SX.zeros(q.numel())))
    elif water.links is None:  # articulated bodies, the caller's water as generalised forces
        a = dyn.forward_dynamics_body(q[nb:], u0, tau, up, none, Q0)
    else:  # articulated bodies, the model's water as the links' wrenches
        twists = rnea(ca.SX.zeros(q.numel()), none)[1]
        a = dyn.forward_dynamics_body(q[nb:], u0, tau, up, water.links(twists), ca.SX.zeros(q.numel()))
    return tau, G.inverse(a - G.rate(dq)), G.transpose(Q0)


@dataclass(frozen=True)
class _Water:
    """A swim's water: ``hydro(q, q̇[, c]) → Q``, and, for the model's own water on a 6-DOF
    base, ``links`` (:func:`symfish.water.hydro.build_link_water`); ``loads`` with runtime coefficients."""

    hydro: ca.Function
    links: ca.Function | None
    loads: CoefficientLoads | None


def _com_rate(model: FishModel, dyn: Dynamics) -> ca.Function:
    """``(q, q̇) → d/dt com`` (m/s) of the rigid fish (for the depth controller)."""
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    com = fish_com(model, dyn.link_poses(q)[2])
    return ca.Function("com_rate", [q, dq], [ca.jtimes(com, q, dq)], ["q", "dq"], ["com_rate"])


def _initial(
    model: FishModel,
    dyn: Dynamics,
    motion: ca.Function,
    mode: str,
    controller: HeadingController | None,
    pose: ca.SX,
    p: ca.SX,
    nw: int,
    t: ca.SX | float,
    u: ca.SX | float,
    loads: CoefficientLoads | None = None,
) -> ca.SX:
    """A state at time ``t``: joints on the gait, base at ``pose`` with zero generalised base
    momentum plus a forward speed ``u`` (m/s) along the heading (``t = u = 0``: released at rest).
    """
    nb = dyn.n_base
    qj, dqj, _ = motion(t, p[:nw])
    q = ca.vertcat(pose, qj)
    D = loads.mass_matrix(q, p[p.numel() - len(coefficient_names(model)) :]) if loads else dyn.mass_matrix(q)
    dqb = -ca.solve(D[:nb, :nb], D[:nb, nb:] @ dqj)
    yaw = pose[nb - 1] if nb == 3 else pose[3]
    dqb[0] += u * ca.cos(yaw)
    dqb[1] += u * ca.sin(yaw)
    ctrl = ca.SX(0, 1)
    if controller:
        ctrl = ca.vertcat(*controller.initial_state(yaw, None if nb == 3 else climb_angle(dqb[:3])))
    if mode == "prescribed":
        return ca.vertcat(t, pose, dqb, ctrl)
    return ca.vertcat(t, q, dqb, dqj, ctrl)
