"""Heading controller: steer the swimmer to a target point by biasing the body wave.

The fish turns by bending: a yaw offset ``δ`` (rad) is added to every joint's
commanded angle (``q_j ← q_wave − δ · b_j``, ``b = 1``), which curves the body
while the wave keeps propelling it. ``δ > 0`` turns the fish counter-clockwise
(to its left; the sign is checked by a test). The controller is smooth, so a
swim stays differentiable for the optimiser:

* the head yaw ψ is low-pass filtered (time constant ``filter_s``) to remove
  the gait's recoil oscillation: ``ψ̇_f = (ψ − ψ_f)/filter_s``;
* bearing error ``e = atan2(sin(β − ψ_f), cos(β − ψ_f))`` with ``β`` the
  bearing of the target seen from the fish's centre of mass;
* PI: ``u = k_p e + k_i z``, ``δ_cmd = δ_max tanh(u/δ_max)`` (a smooth
  saturation), ``ż = e (1 − tanh²(u/δ_max))`` (smooth conditional
  integration: the integral stops growing when the offset saturates);
* ``δ`` follows ``δ_cmd`` through a critically damped 2nd-order filter of
  bandwidth ``bandwidth_rad_s``, so ``δ, δ̇, δ̈`` are states and the joint
  accelerations stay explicit.

Controller states: ``(ψ_f, z, δ, δ̇)``; parameters (in the simulation's ``p``
after the wave parameters): ``(x_T, y_T, k_p, k_i, δ_max, enabled)``.
Stopping rule: a swim ends when the centre of mass first comes within
``stop_radius_m`` of the target (applied to the sampled trajectory by
:func:`symfish.swim.simulate.truncate_at_target`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

__all__ = ["HeadingController", "N_CONTROL_STATES", "N_CONTROL_PARAMS", "controller_rhs"]

N_CONTROL_STATES = 4
N_CONTROL_PARAMS = 6


@dataclass(frozen=True)
class HeadingController:
    """PI heading controller; gains in rad of offset per rad (k_p) and per rad·s (k_i).

    ``target_m`` (x, y) in metres; ``max_offset_rad`` the offset saturation;
    ``filter_s`` heading filter time constant (s); ``bandwidth_rad_s`` of the
    offset filter; ``stop_radius_m`` the stopping distance; ``enabled=False``
    swims open loop (offset 0).
    """

    target_m: tuple[float, float] = (0.9, 0.3)
    kp: float = 4.0
    ki: float = 0.3
    max_offset_rad: float = 0.5
    filter_s: float = 0.5
    bandwidth_rad_s: float = 6.0
    stop_radius_m: float = 0.03
    enabled: bool = True

    def params(self) -> list[float]:
        """The controller's slice of the simulation parameter vector."""
        return [self.target_m[0], self.target_m[1], self.kp, self.ki, self.max_offset_rad,
                1.0 if self.enabled else 0.0]

    def initial_state(self, psi0: float) -> list[float]:
        """Controller states at the start: filter on the initial heading, no offset."""
        return [psi0, 0.0, 0.0, 0.0]


def controller_rhs(ctrl: HeadingController, c: ca.SX, pos: ca.SX, psi: ca.SX,
                   pc: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """(ċ, δ, δ̇, δ̈) for controller states ``c``, COM ``pos`` (2), head yaw ``psi``."""
    psi_f, z, delta, ddelta = c[0], c[1], c[2], c[3]
    xt, yt, kp, ki, dmax, on = (pc[i] for i in range(N_CONTROL_PARAMS))
    beta = ca.atan2(yt - pos[1], xt - pos[0])
    e = ca.atan2(ca.sin(beta - psi_f), ca.cos(beta - psi_f))
    sat = ca.tanh((kp * e + ki * z) / dmax)
    cmd = on * dmax * sat
    w = ctrl.bandwidth_rad_s
    dddelta = w * w * (cmd - delta) - 2 * w * ddelta
    cdot = ca.vertcat((psi - psi_f) / ctrl.filter_s, on * e * (1 - sat * sat), ddelta, dddelta)
    return cdot, delta, ddelta, dddelta
