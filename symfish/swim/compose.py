"""A swim's ODE ``ẋ = f(x, p)`` composed from the parts its :class:`~symfish.swim.spec.SwimSpec` names.

State ``x = (t, states, their speeds, controller states)``, parameters
``p = (wave parameters, controller parameters, runtime coefficients)``
(``_Layout``). The parts, each from one field of the spec:

* the joint wave: the spec's ``motion`` at ``(t, p_wave)``
  (:class:`~symfish.swim.drive.JointWave`);
* the heading controller (``_steering``, :func:`symfish.swim.control.steer`):
  its ODE and the offsets it takes off the wave;
* the water (:func:`swim_water`): the model's own or a
  caller's, with the runtime coefficients' blended loads;
* the base's equations of motion (``_equations``): planar
  (:class:`~symfish.swim.equations.PlanarEquations`, in the level frame with the model's own
  water at its file's coefficients, or
  :class:`~symfish.swim.equations.LeanPlanarEquations`) or 6-DOF
  (:class:`~symfish.swim.level_frame.LevelFrameEquations`);
* the joint drive (``_drive``): prescribed joints or servos
  (:mod:`symfish.swim.drive`), which picks the states and solves the equations;
* the time-only terms (``_TimeTerms``): when the joints are prescribed,
  no controller bends the wave and the equations have terms of the joint angles
  alone, they become an input that an RK4 step computes once per step;
* the outputs (:mod:`symfish.swim.outputs`) and the initial state
  (``_initial``: joints on the gait, zero base momentum).

On a 6-DOF base the Euler angles are singular at pitch ±90°:
:mod:`symfish.swim.simulate` refuses a swim that comes near it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.aba import articulated_body
from symfish.compile.functionset import Dynamics
from symfish.compile.rnea import model_chain, rnea_body_chain
from symfish.model.fish import FishModel
from symfish.swim.coefficients import coefficient_loads
from symfish.swim.control import climb_angle, control_sizes, steer
from symfish.swim.drive import Equations, JointWave, PrescribedDrive, ServoDrive
from symfish.swim.equations import LeanPlanarEquations, PlanarEquations
from symfish.swim.level_frame import LevelFrameEquations, composite_blocks
from symfish.swim.loads import Water
from symfish.swim.outputs import com_rate, fish_com, output_rows, row_slices
from symfish.swim.spec import SwimSpec
from symfish.swim.swimmer import SwimSystem
from symfish.water.hydro import build_hydro, build_link_water
from symfish.water.records import coefficient_names, default_coefficients

__all__ = ["compose_swim", "swim_water"]

#: how closely a chain's own pass (composite inertias, articulated body, head-frame bias) must give the
#: derived dynamics at a sample pose, relative to their largest entry, to stand in for them
AGREE_RTOL = 1e-12


def compose_swim(spec: SwimSpec) -> SwimSystem:
    """The swimmer of ``spec``: its ODE, outputs, initial state and the integrators' helpers."""
    model, dyn, drive = spec.model, spec.dynamics, _drive(spec)
    lay = _Layout.of(spec, drive)
    cdot, wave, delta = _steering(spec, drive, lay, JointWave(*spec.motion(lay.t, lay.wave_params)))
    water = swim_water(model, dyn, spec.hydro, spec.coefficients)
    eqs = _equations(spec, water, lay.coef)
    cache = _TimeTerms.of(eqs, wave) if _time_only(spec, drive, eqs) else None
    if cache is not None:
        wave, eqs = cache.wave, dataclasses.replace(eqs, joint_terms=cache.joint_terms)
    q, dq = drive.configuration(lay.qs, lay.dqs, wave)
    tau, ddqs, Q = drive.accelerations(eqs, q, dq, wave)
    xdot = ca.vertcat(1, lay.dqs, ddqs, cdot)
    stiff = drive.servo_loop(dyn, water.loads, lay.coef, lay.t, q, lay.dqs, tau)
    parts = output_rows(model, dyn, lay.t, q, dq, tau, Q, delta)
    y, power = ca.vertcat(*parts.values()), parts["servo_power"]
    fns = {}
    if cache is not None:
        fns = cache.functions(lay, xdot, power)
        xdot, y, power = (ca.substitute(e, cache.T, cache.terms) for e in (xdot, y, power))
    fns = _functions(spec, drive, lay, water, xdot, y, power) | fns
    if stiff is not None:
        names = ["M_v", "k_q", "k_v", "tau_t", "k_q_alt", "k_v_alt"]
        fns["stiff"] = ca.Function("swim_servo_loop", [lay.x, lay.p], list(stiff), ["x", "p"], names)
    coefs = spec.coefficients
    return SwimSystem(
        model.name,
        spec.mode,
        dyn.n_q,
        dyn.n_base,
        lay.nw,
        spec.controller,
        row_slices(parts),
        fns,
        family=spec.family,
        ramp_s=spec.ramp_s,
        body_length_m=model.body_length_m,
        frequency_index=spec.frequency_index,
        coefficient_names=coefficient_names(model) if coefs else (),
        default_coefficients=tuple(default_coefficients(model)) if coefs else (),
    )


@dataclass(frozen=True)
class _Layout:
    """The symbols ``x`` and ``p`` and their pieces (module docstring)."""

    x: ca.SX
    p: ca.SX
    nqs: int
    nw: int
    npc: int

    @staticmethod
    def of(spec: SwimSpec, drive: PrescribedDrive | ServoDrive) -> _Layout:
        nb, nqs = spec.dynamics.n_base, drive.n_states(spec.dynamics)
        nc, npc = control_sizes(nb) if spec.controller else (0, 0)
        nco = len(coefficient_names(spec.model)) if spec.coefficients else 0
        nw = spec.n_wave_params
        return _Layout(ca.SX.sym("x", 1 + 2 * nqs + nc), ca.SX.sym("p", nw + npc + nco), nqs, nw, npc)

    @property
    def t(self) -> ca.SX:
        return self.x[0]

    @property
    def qs(self) -> ca.SX:
        return self.x[1 : 1 + self.nqs]

    @property
    def dqs(self) -> ca.SX:
        return self.x[1 + self.nqs : 1 + 2 * self.nqs]

    @property
    def c(self) -> ca.SX:
        return self.x[1 + 2 * self.nqs :]

    @property
    def wave_params(self) -> ca.SX:
        return self.p[: self.nw]

    @property
    def controller_params(self) -> ca.SX:
        return self.p[self.nw : self.nw + self.npc]

    @property
    def coef(self) -> ca.SX:
        return self.p[self.nw + self.npc :]


def _drive(spec: SwimSpec) -> PrescribedDrive | ServoDrive:
    """The joint drive of ``spec.mode``."""
    return ServoDrive(spec.servos) if spec.mode == "torque" else PrescribedDrive()


def _equations(spec: SwimSpec, water: Water, coef: ca.SX) -> Equations:
    """The base's equations of motion: 6-DOF level frame, planar lean or planar."""
    if spec.base != "planar":
        chain = _composite_chain(spec) if spec.mode == "prescribed" and not spec.coefficients else None
        own = spec.mode == "torque" and water.links is not None and not spec.coefficients
        articulated = _articulated_chain(spec) if own else None
        return LevelFrameEquations(spec.dynamics, water, coef, chain=chain, articulated=articulated)
    if spec.lean:
        return LeanPlanarEquations(spec.dynamics, water, coef)
    if spec.hydro is not None or spec.coefficients:  # a caller's water, or runtime coefficients: world frame
        return PlanarEquations(spec.dynamics, water, coef)
    eqs = PlanarEquations(spec.dynamics, water, coef, level=True, body=rnea_body_chain(*model_chain(spec.model)))
    if spec.mode != "prescribed" and not _body_pass_agrees(eqs):
        eqs = dataclasses.replace(eqs, body=None)  # the servo-driven swim's bias − Q as derived
    if spec.mode != "prescribed":  # servo-driven: the chain's articulated bodies where they give its D's answer
        eqs = dataclasses.replace(eqs, articulated=_planar_articulated_chain(spec, eqs))
    return eqs  # the model's own: still water


def _body_pass_agrees(eqs: PlanarEquations) -> bool:
    """Whether ``eqs``' head-frame pass gives ``bias − Q`` of its derived dynamics and generalised
    water (at a bent, moving pose, to 1e-12 of their largest): a driven swim then takes it."""
    dyn, nb = eqs.dyn, eqs.dyn.n_base
    nj = dyn.n_q - nb
    rng = np.random.default_rng(7)
    qj, u = rng.uniform(-0.6, 0.6, nj), 0.3 * rng.normal(size=dyn.n_q)
    _, bias, Q = eqs.loads(ca.SX(np.r_[np.zeros(nb), qj]), ca.SX(u))
    return _agrees(ca.evalf(eqs._body_residual(ca.SX(qj), ca.SX(u), ca.SX.zeros(nj))), ca.evalf(bias - Q))


def _planar_articulated_chain(spec: SwimSpec, eqs: PlanarEquations) -> tuple | None:
    """The model's chain (wet, else dry) whose articulated-body pass in the plane gives ``eqs``'
    driven accelerations (``D`` factorised) at a turned, bent, moving pose under joint torques, to
    1e-12 of their largest, or None (also where ``driven`` would not take the pass: not the level
    fish in the model's own still water)."""
    if not eqs.in_own_still_water:
        return None
    nq, nb = eqs.dyn.n_q, eqs.dyn.n_base
    rng = np.random.default_rng(11)
    q = np.r_[rng.normal(size=nb), rng.uniform(-0.6, 0.6, nq - nb)]
    dq, tau = 0.3 * rng.normal(size=nq), 0.05 * rng.normal(size=nq - nb)
    want = ca.evalf(eqs.driven(ca.SX(q), ca.SX(dq), ca.SX(tau))[0])

    def matches(chain: tuple) -> bool:
        got = dataclasses.replace(eqs, articulated=chain).driven(ca.SX(q), ca.SX(dq), ca.SX(tau))[0]
        return _agrees(ca.evalf(got), want)

    return _first_chain(spec, matches)


def _composite_chain(spec: SwimSpec) -> tuple | None:
    """The model's chain (wet, else dry) whose composite inertias are ``spec.dynamics``' mass
    matrix (base and joint-base blocks at a bent pose, to 1e-12 of its largest entry), or None."""
    nj = spec.dynamics.n_q - spec.dynamics.n_base
    qj = np.linspace(0.3, -0.4, nj) if nj > 1 else np.full(nj, 0.3)
    D = np.asarray(spec.dynamics.mass_matrix(np.r_[np.zeros(spec.dynamics.n_base), qj]))
    want = np.r_[D[:6, :6].ravel(), D[6:, :6].ravel()]

    def matches(chain: tuple) -> bool:
        D_bb, D_jb = (np.asarray(ca.evalf(B)) for B in composite_blocks(*chain, ca.SX(qj)))
        return _agrees(np.r_[D_bb.ravel(), D_jb.ravel()], want)

    return _first_chain(spec, matches)


def _articulated_chain(spec: SwimSpec) -> tuple | None:
    """The model's chain (wet, else dry) whose articulated-body pass is ``spec.dynamics``'
    ``forward_dynamics_body`` (accelerations at a bent, moving pose under wrenches, to 1e-12 of
    their largest), or None."""
    dyn = spec.dynamics
    nj = dyn.n_q - dyn.n_base
    rng = np.random.default_rng(5)
    qj, u, tau = rng.uniform(-0.6, 0.6, nj), rng.normal(size=6 + nj), rng.normal(size=nj)
    up, w = np.array([0.3, -0.2, 0.93]), 0.1 * rng.normal(size=(6, nj + 1))
    want = dyn.forward_dynamics_body(qj, u, tau, up, w, np.zeros(6 + nj))

    def matches(chain: tuple) -> bool:
        du = articulated_body(*chain, ca.SX(qj), ca.SX(u), ca.SX(tau), ca.SX(up), lambda _t: ca.SX(w), ca.SX(6 + nj, 1))
        return _agrees(ca.evalf(du), want)

    return _first_chain(spec, matches)


def _agrees(got, want) -> bool:  # noqa: ANN001 - arrays, DM
    """Whether ``got`` equals ``want`` within :data:`AGREE_RTOL` of ``want``'s largest entry (both
    flattened): a chain's own pass then stands in for the derived dynamics it was checked against."""
    got, want = np.asarray(got, dtype=float).ravel(), np.asarray(want, dtype=float).ravel()
    return bool(np.abs(got - want).max() <= AGREE_RTOL * np.abs(want).max())


def _first_chain(spec: SwimSpec, matches: Callable[[tuple], bool]) -> tuple | None:
    """The model's chain (DH rows, link bodies), with its water if ``matches`` accepts it, else dry, or None."""
    for wet in (True, False):
        chain = model_chain(spec.model, water=wet)
        if matches(chain):
            return chain
    return None


def _steering(
    spec: SwimSpec, drive: PrescribedDrive | ServoDrive, lay: _Layout, wave: JointWave
) -> tuple[ca.SX, JointWave, ca.SX]:
    """(the controller's ODE, the wave it commands, heading offset δ (rad)); the wave as it is
    and no states without a controller. The controller sees the fish on the uncorrected wave."""
    if spec.controller is None:
        return ca.SX(0, 1), wave, ca.SX(0)
    model, dyn, nb = spec.model, spec.dynamics, spec.dynamics.n_base
    q, dq = drive.configuration(lay.qs, lay.dqs, wave)
    com_now = fish_com(model, dyn.link_poses(q)[2])
    rate = None if nb == 3 else com_rate(model, dyn)(q, dq)  # depth: the COM's climb
    cdot, offsets, delta = steer(spec.controller, model, lay.c, com_now, lay.qs[:nb], rate, lay.controller_params)
    return cdot, wave.offset(offsets), delta


def _time_only(spec: SwimSpec, drive: PrescribedDrive | ServoDrive, eqs: Equations) -> bool:
    """Whether the joints and the equations' joint terms are functions of ``(t, p)`` alone."""
    return not drive.joints_are_states and spec.controller is None and eqs.time_terms


@dataclass(frozen=True)
class _TimeTerms:
    """The terms of ``(t, p)`` alone, ``terms`` (the joint wave, then the equations' joint terms),
    and the symbol ``T`` that stands for them in the cached Functions."""

    terms: ca.SX
    T: ca.SX
    n_joints: int

    @staticmethod
    def of(eqs: LevelFrameEquations, wave: JointWave) -> _TimeTerms:
        terms = ca.vertcat(wave.q, wave.dq, wave.ddq, eqs.joint_terms_of(wave.q))
        return _TimeTerms(terms, ca.SX.sym("T", terms.numel()), wave.q.numel())

    @property
    def wave(self) -> JointWave:
        nj, T = self.n_joints, self.T
        return JointWave(T[:nj], T[nj : 2 * nj], T[2 * nj : 3 * nj])

    @property
    def joint_terms(self) -> ca.SX:
        return self.T[3 * self.n_joints :]

    def functions(self, lay: _Layout, xdot: ca.SX, power: ca.SX) -> dict[str, ca.Function]:
        """``time_terms(t, p) → T``, ``rhs_cached(x, p, T)`` and ``power_cached(x, p, T)``."""
        x, p, T = lay.x, lay.p, self.T
        return {
            "time_terms": ca.Function("swim_time_terms", [lay.t, p], [self.terms], ["t", "p"], ["T"]),
            "rhs_cached": ca.Function("swim_rhs_cached", [x, p, T], [xdot], ["x", "p", "T"], ["xdot"]),
            "power_cached": ca.Function("swim_power_cached", [x, p, T], [power], ["x", "p", "T"], ["P"]),
        }


def _functions(
    spec: SwimSpec, drive: PrescribedDrive | ServoDrive, lay: _Layout, water: Water, xdot: ca.SX, y: ca.SX, P: ca.SX
) -> dict[str, ca.Function]:
    """``rhs``, ``output``, ``power``, ``initial`` and ``probe`` (:class:`~symfish.swim.swimmer.SwimSystem`)."""
    x, p, t = lay.x, lay.p, lay.t
    pose, u = ca.SX.sym("pose", spec.dynamics.n_base), ca.SX.sym("u")
    x0 = _initial(spec, drive, water, lay, pose, 0, 0)
    xt = _initial(spec, drive, water, lay, pose, t, u)
    return {
        "rhs": ca.Function("swim_rhs", [x, p], [xdot], ["x", "p"], ["xdot"]),
        "output": ca.Function("swim_output", [x, p], [y], ["x", "p"], ["y"]),
        "initial": ca.Function("swim_initial", [pose, p], [x0], ["pose", "p"], ["x0"]),
        "probe": ca.Function("swim_probe", [t, pose, u, p], [xt], ["t", "pose", "u", "p"], ["x"]),
        "power": ca.Function("swim_power", [x, p], [P], ["x", "p"], ["P"]),
    }


def _initial(
    spec: SwimSpec,
    drive: PrescribedDrive | ServoDrive,
    water: Water,
    lay: _Layout,
    pose: ca.SX,
    t: ca.SX | float,
    u: ca.SX | float,
) -> ca.SX:
    """A state at time ``t``: joints on the gait, base at ``pose`` with zero generalised base
    momentum plus a forward speed ``u`` (m/s) along the heading (``t = u = 0``: released at rest).
    """
    dyn, nb = spec.dynamics, spec.dynamics.n_base
    qj, dqj, _ = spec.motion(t, lay.wave_params)
    q = ca.vertcat(pose, qj)
    D = water.loads.mass_matrix(q, lay.coef) if water.loads else dyn.mass_matrix(q)
    dqb = -ca.solve(D[:nb, :nb], D[:nb, nb:] @ dqj)
    yaw = pose[nb - 1] if nb == 3 else pose[3]
    dqb[0] += u * ca.cos(yaw)
    dqb[1] += u * ca.sin(yaw)
    ctrl = ca.SX(0, 1)
    if spec.controller:
        ctrl = ca.vertcat(*spec.controller.initial_state(yaw, None if nb == 3 else climb_angle(dqb[:3])))
    return drive.state(t, pose, qj, dqb, dqj, ctrl)


def swim_water(model: FishModel, dyn: Dynamics, hydro: ca.Function | None, coefficients: bool) -> Water:
    """The water of a swim: ``hydro`` or the model's own, with runtime coefficients if asked."""
    own = hydro is None
    hydro = hydro if hydro is not None else build_hydro(model, dyn, coefficients=coefficients)
    loads = coefficient_loads(model, dyn, hydro) if coefficients else None
    level = own and (dyn.n_base == 6 or not coefficients)  # the link-frame water's users (_equations)
    links = build_link_water(model, coefficients=coefficients) if level else None
    return Water(hydro, links, loads)
