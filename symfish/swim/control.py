"""Heading and depth controller: steer the swimmer to a target point by biasing the body wave.

The fish turns by bending: a heading offset ``δ`` (rad) is taken off every
yaw joint's commanded angle (``q_j ← q_wave − δ · b_j``, ``b_j`` the joint's
sign from :meth:`~symfish.model.FishModel.joint_kinds`: 1 for every joint of
the bundled planar fish), which curves the body while the wave keeps
propelling it. ``δ > 0`` turns the fish counter-clockwise (to its left; the
sign is checked by a test). On a 6-DOF base a pitch offset ``ε`` is taken off
the most caudal pitch joint the same way (``q_j ← q_wave − ε · b_j``): ``ε >
0`` bends the tail down, pitches the nose down (θ, the Z-Y-X pitch, grows) and
the fish dives (checked by a test). Why the caudal joint alone: on
``paper_fish_3d`` with the default lh-cubic wave (torque mode, steady 4–8 s)
0.1 rad on both pitch joints dives at 6.4° (0.18 m/s), 0.2 rad on the tail
pitch joint at 9.3° (0.16 m/s) — the steepest dive of any single offset tried;
more bend slows the fish and turns the dive into a climb (0.45 rad: +10°), so
the offset bound ``max_pitch_offset_rad`` is 0.2 rad. The controller
is smooth, so a swim stays differentiable for the optimiser:

* the head yaw ψ is low-pass filtered (time constant ``filter_s``) to
  remove the gait's recoil: ``ψ̇_f = (ψ − ψ_f)/filter_s``;
* heading error ``e = atan2(sin(β − ψ_f), cos(β − ψ_f))``, ``β`` the bearing
  of the target seen from the fish's centre of mass in the horizontal plane;
* depth: the climb angle of the centre of mass's path ``γ_v = atan2(ż, √(ẋ²
  + ẏ² + v₀²))`` (``v₀`` = 1 cm/s keeps it defined at rest; the head's path
  is biased by the gait's pitching recoil by 1–2°, which left the fish 3–5 cm
  short of a target 0.2 m deeper), filtered (time constant ``climb_filter_s``)
  to ``γ_f``, is steered to ``γ_d = γ_lim tanh(atan2(z_T − z, ρ_e)/γ_lim)``:
  the target's elevation seen from the centre of mass over the horizontal
  distance ``ρ`` or a look-ahead ``Δ`` (``lookahead_m``) if that is shorter,
  smoothly ``ρ_e = ρ Δ/√(ρ² + Δ²)``, so a fish far away starts to change
  depth at once (it has a few degrees of climb at most) and near the target
  aims at it; ``γ_lim = max_pitch_rad``, a smooth bound far from the Euler
  singularity at ±90°. Error ``e_θ = γ_f − γ_d`` (> 0: the fish climbs too
  steeply, and a positive ε pitches it down). The head's pitch angle itself
  is no measure of where the fish goes: bending the pitch joints tilts the head
  against the body (recoil) while the body's path stays level;
* each channel is a PI: ``u = k_p e + k_i z``, ``offset_cmd = o_max
  tanh(u/o_max)`` (a smooth saturation), ``ż = e (1 − tanh²(u/o_max))``
  (smooth conditional integration: the integral stops growing when the
  offset saturates);
* each offset follows its command through a critically damped 2nd-order
  filter of bandwidth ``bandwidth_rad_s``, so offset, rate and acceleration
  are states and the joint accelerations stay explicit.

Planar base: states ``(ψ_f, z, δ, δ̇)``, parameters (in the simulation's
``p`` after the wave parameters) ``(x_T, y_T, k_p, k_i, δ_max, enabled)``.
6-DOF base: states ``(ψ_f, z, δ, δ̇, γ_f, z_θ, ε, ε̇)``, parameters those six
then ``(z_T, k_p,θ, k_i,θ, ε_max)``. The planar controller is the heading
channel alone (the same expressions, so planar swims are unchanged).

Depth settings (measured on ``paper_fish_3d``, lh-cubic at 0.1 L, torque mode,
20 s, 3 cm stop radius, with swim3d's 6-DOF physics): from (0, 0, 0) heading
+x, targets 0.2 m deeper 1.3 / 1.5 / 1.7 m to the left, 1.5 m to the right,
0.2 m higher 1.5 m to the left, 1.5 and 2.0 m ahead: closest approach 3.2 /
0.9 / 0.2 / 0.5 / 0.3 / 2.2 / 5.0 cm (``k_p,θ`` = 1, ``k_i,θ`` = 0.5 per
rad·s, 0.2 s climb filter; 1.5 and 0.3 with the 0.5 s heading filter missed
three of them). The fish dives at 10–13° at most, so a target much deeper than
its distance allows is circled, not reached.

Default gains: the steering authority of a fish grows with the number of
joints that take the offset, so :func:`scaled_controller` divides the offset
bounds by ``n_yaw / 2`` (``n_pitch / 2``): the paper fish's two yaw joints
keep the published settings, and a fish with more joints bends its body by the
same total angle.

Stopping rule: a swim ends when the centre of mass first comes within
``stop_radius_m`` of the target — the 3-D distance on a 6-DOF base
(:func:`target_distance`, used by :mod:`symfish.studies.p2p` and
:func:`symfish.swim.simulate.truncate_at_target`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from symfish.infra.errors import BadValue, SimulationError
from symfish.model.fish import FishModel

__all__ = [
    "HeadingController",
    "N_CONTROL_STATES",
    "N_CONTROL_PARAMS",
    "CONTROL_PARAMS",
    "CONTROL_PARAMS_6DOF",
    "control_params",
    "control_vector",
    "controller_rhs",
    "control_sizes",
    "steer",
    "offset_basis",
    "scaled_controller",
    "target_distance",
    "climb_angle",
    "REFERENCE_JOINTS",
    "CLIMB_V0_M_S",
]

N_CONTROL_STATES = 4  #: planar base
#: The controller's slice of the swim parameter vector, by name: the heading channel (target x, y
#: in m, k_p, k_i, offset bound in rad, on = 1/off = 0), then on a 6-DOF base the depth channel.
CONTROL_PARAMS: tuple[str, ...] = ("target_x", "target_y", "kp", "ki", "max_offset", "on")
CONTROL_PARAMS_6DOF: tuple[str, ...] = (*CONTROL_PARAMS, "target_z", "kp_pitch", "ki_pitch", "max_pitch_offset")
N_CONTROL_PARAMS = len(CONTROL_PARAMS)  #: planar base
CLIMB_V0_M_S = 0.01  #: regularises the climb angle at rest (m/s)
#: joints per channel the default offset bounds are set for (the paper fish's two yaw joints)
REFERENCE_JOINTS = 2


@dataclass(frozen=True)
class HeadingController:
    """PI heading (and depth) controller; gains in rad of offset per rad (k_p) and per rad·s (k_i).

    ``target_m`` (x, y) or (x, y, z) in metres (z only on a 6-DOF base; a
    2-D target there means z = 0); ``max_offset_rad`` the heading offset
    saturation per yaw joint; ``filter_s`` attitude filter time constant (s);
    ``bandwidth_rad_s`` of the offset filters; ``stop_radius_m`` the stopping
    distance; ``enabled=False`` swims open loop (offsets 0). Depth channel
    (6-DOF only): ``kp_pitch``, ``ki_pitch``, ``max_pitch_offset_rad`` per
    pitch joint, ``max_pitch_rad`` the steepest commanded climb or dive (rad) and
    ``lookahead_m`` the depth look-ahead distance (m), ``climb_filter_s`` the climb
    angle's filter time constant (s).
    """

    target_m: tuple[float, ...] = (0.9, 0.3)
    kp: float = 4.0
    ki: float = 0.3
    max_offset_rad: float = 0.5
    filter_s: float = 0.5
    bandwidth_rad_s: float = 6.0
    stop_radius_m: float = 0.03
    enabled: bool = True
    kp_pitch: float = 1.0
    ki_pitch: float = 0.5
    max_pitch_offset_rad: float = 0.2
    max_pitch_rad: float = 0.3
    lookahead_m: float = 0.5
    climb_filter_s: float = 0.2

    def target3(self) -> tuple[float, float, float]:
        """The target as (x, y, z) (m): z = 0 for a 2-D target."""
        t = tuple(float(v) for v in self.target_m)
        return (t[0], t[1], t[2] if len(t) > 2 else 0.0)

    def params(self, n_base: int = 3) -> list[float]:
        """The controller's slice of the simulation parameter vector (planar or 6-DOF base)."""
        tx, ty, tz = self.target3()
        if n_base == 3 and len(self.target_m) > 2:
            raise SimulationError(
                "a planar fish swims in the plane: its target is (x, y)",
                [BadValue("target_m", tuple(self.target_m), "two numbers (m) for a planar base")],
            )
        values = {
            "target_x": tx,
            "target_y": ty,
            "kp": self.kp,
            "ki": self.ki,
            "max_offset": self.max_offset_rad,
            "on": 1.0 if self.enabled else 0.0,
            "target_z": tz,
            "kp_pitch": self.kp_pitch,
            "ki_pitch": self.ki_pitch,
            "max_pitch_offset": self.max_pitch_offset_rad,
        }
        return control_vector(values, n_base)

    def initial_state(self, psi0: float, gamma0: float | None = None) -> list:
        """Controller states at the start: filters on the initial heading (and climb angle
        ``gamma0``, rad, only on a 6-DOF base), no offsets."""
        planar = [psi0, 0.0, 0.0, 0.0]
        return planar if gamma0 is None else planar + [gamma0, 0.0, 0.0, 0.0]


def control_params(n_base: int) -> tuple[str, ...]:
    """The names of the controller's parameters, in vector order, on a planar (3) or 6-DOF (6) base."""
    return CONTROL_PARAMS if n_base == 3 else CONTROL_PARAMS_6DOF


def control_vector(values: Mapping[str, Any], n_base: int) -> list[Any]:
    """``values`` (name → number or symbol) as the controller's slice of the parameter vector."""
    return [values[name] for name in control_params(n_base)]


def _named(pc: ca.SX, n_base: int) -> dict[str, ca.SX]:
    return {name: pc[i] for i, name in enumerate(control_params(n_base))}


def control_sizes(n_base: int) -> tuple[int, int]:
    """(controller states, controller parameters) on a planar (3) or 6-DOF (6) base."""
    return (N_CONTROL_STATES if n_base == 3 else 2 * N_CONTROL_STATES, len(control_params(n_base)))


def scaled_controller(model: FishModel, ctrl: HeadingController | None = None) -> HeadingController:
    """``ctrl`` (default settings) with its offset bounds shared among the joints that take them.

    Each yaw (pitch) joint takes the offset, so the body's total bend is the
    bound times their number: the bounds are divided by ``n / REFERENCE_JOINTS``
    (≥ 1), so the paper fish keeps the default and a 4-joint fish bends as much
    in total. The proportional gains scale the same way (the offset per rad of error).
    """
    ctrl = ctrl or HeadingController()
    kinds = [k for k, _ in model.joint_kinds()]
    sy = max(1.0, kinds.count("yaw") / REFERENCE_JOINTS)
    sp = max(1.0, kinds.count("pitch") / REFERENCE_JOINTS)
    return replace(
        ctrl,
        kp=ctrl.kp / sy,
        ki=ctrl.ki / sy,
        max_offset_rad=ctrl.max_offset_rad / sy,
        kp_pitch=ctrl.kp_pitch / sp,
        ki_pitch=ctrl.ki_pitch / sp,
        max_pitch_offset_rad=ctrl.max_pitch_offset_rad / sp,
    )


def offset_basis(model: FishModel) -> np.ndarray:
    """Joints × 2: how the heading (column 0) and pitch (column 1) offsets enter each joint (signs).

    The heading offset goes to every yaw joint; the pitch offset to the most
    caudal pitch joint (see the module docstring for why).
    """
    B = np.zeros((model.n_joints, 2))
    kinds = model.joint_kinds()
    for j, (kind, sign) in enumerate(kinds):
        if kind == "yaw":
            B[j, 0] = sign
    pitch = [j for j, (kind, _) in enumerate(kinds) if kind == "pitch"]
    if pitch:
        B[pitch[-1], 1] = kinds[pitch[-1]][1]
    return B


def target_distance(points: np.ndarray, target: tuple[float, ...]) -> np.ndarray:
    """Distance (m) of each row of ``points`` (N × 2 or N × 3) to ``target``, in as many
    dimensions as the points have (a missing target z is 0)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    tgt = np.zeros(pts.shape[1])
    given = np.asarray(target, dtype=float)[: pts.shape[1]]
    tgt[: given.size] = given
    return np.linalg.norm(pts - tgt, axis=1)


def _channel(
    e: ca.SX, z: ca.SX, offset: ca.SX, rate: ca.SX, kp: ca.SX, ki: ca.SX, omax: ca.SX, on: ca.SX, w: float
) -> tuple[ca.SX, ca.SX]:
    """One PI channel: (ż, offset acceleration) for error e, integral z, offset and its rate."""
    sat = ca.tanh((kp * e + ki * z) / omax)
    cmd = on * omax * sat
    accel = w * w * (cmd - offset) - 2 * w * rate
    return on * e * (1 - sat * sat), accel


def controller_rhs(
    ctrl: HeadingController, c: ca.SX, pos: ca.SX, psi: ca.SX, pc: ca.SX
) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """(ċ, δ, δ̇, δ̈) of the heading channel for states ``c``, COM ``pos`` (x, y), head yaw ``psi``."""
    psi_f, z, delta, ddelta = c[0], c[1], c[2], c[3]
    p = _named(pc, 3)  # the heading channel leads either layout
    xt, yt, kp, ki, dmax, on = (p[n] for n in CONTROL_PARAMS)
    beta = ca.atan2(yt - pos[1], xt - pos[0])
    e = ca.atan2(ca.sin(beta - psi_f), ca.cos(beta - psi_f))
    zdot, dddelta = _channel(e, z, delta, ddelta, kp, ki, dmax, on, ctrl.bandwidth_rad_s)
    cdot = ca.vertcat((psi - psi_f) / ctrl.filter_s, zdot, ddelta, dddelta)
    return cdot, delta, ddelta, dddelta


def climb_angle(velocity: ca.SX) -> ca.SX:
    """Climb angle (rad, > 0 up) of a velocity (x, y, z; m/s), defined at rest (v₀ = 1 cm/s)."""
    return ca.atan2(velocity[2], ca.sqrt(velocity[0] ** 2 + velocity[1] ** 2 + CLIMB_V0_M_S**2))


def _depth_rhs(
    ctrl: HeadingController, c: ca.SX, pos: ca.SX, gamma: ca.SX, pc: ca.SX
) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """(ċ_θ, ε, ε̇, ε̈) of the depth channel: states ``c`` = (γ_f, z_θ, ε, ε̇), COM ``pos``
    (x, y, z), the head's climb angle ``gamma``."""
    gamma_f, z, eps, deps = c[0], c[1], c[2], c[3]
    p = _named(pc, 6)
    xt, yt, on, zt, kp, ki, emax = (
        p[n] for n in ("target_x", "target_y", "on", "target_z", "kp_pitch", "ki_pitch", "max_pitch_offset")
    )
    rho2 = (xt - pos[0]) ** 2 + (yt - pos[1]) ** 2 + 1e-6
    look = ctrl.lookahead_m
    rho = ca.sqrt(rho2) * look / ca.sqrt(rho2 + look * look)  # the shorter of ρ and Δ, smoothly
    lim = ctrl.max_pitch_rad
    gamma_d = lim * ca.tanh(ca.atan2(zt - pos[2], rho) / lim)
    zdot, ddeps = _channel(gamma_f - gamma_d, z, eps, deps, kp, ki, emax, on, ctrl.bandwidth_rad_s)
    return ca.vertcat((gamma - gamma_f) / ctrl.climb_filter_s, zdot, deps, ddeps), eps, deps, ddeps


def steer(
    ctrl: HeadingController, model: FishModel, c: ca.SX, com: ca.SX, base: ca.SX, com_rate: ca.SX | None, pc: ca.SX
) -> tuple[ca.SX, tuple[ca.SX, ca.SX, ca.SX], ca.SX]:
    """Controller ODE and the joint offsets it commands.

    ``c`` controller states, ``com`` the centre of mass (x, y[, z]) and
    ``com_rate`` its velocity (6-DOF only; m, m/s), ``base`` the base
    coordinates (planar (x, y, ψ) or 6-DOF (x, y, z, ψ, θ, φ)), ``pc`` the
    controller parameters. Returns ``(ċ, (q_off, q̇_off, q̈_off),
    δ)``: subtract the offsets from the wave's joint angles, speeds and
    accelerations; ``δ`` is the heading offset (rad) for the outputs.
    """
    if base.numel() == 3:  # planar: the heading channel alone, every joint takes δ
        cdot, d0, d1, d2 = controller_rhs(ctrl, c, com, base[2], pc)
        return cdot, (d0, d1, d2), d0
    if com.numel() < 3 or com_rate is None:
        raise SimulationError(
            "the depth controller needs the centre of mass's height",
            [BadValue("com", com.numel(), "3 rows (x, y, z) and their rates")],
        )
    B = ca.DM(offset_basis(model))
    hdot, d0, d1, d2 = controller_rhs(ctrl, c[:4], com, base[3], pc)
    pdot, e0, e1, e2 = _depth_rhs(ctrl, c[4:], com, climb_angle(com_rate), pc)
    offs = tuple(B @ ca.vertcat(a, b) for a, b in ((d0, e0), (d1, e1), (d2, e2)))
    return ca.vertcat(hdot, pdot), offs, d0  # type: ignore[return-value]
