"""The swimmer's ODE as data: :class:`SwimSystem` (what :func:`~symfish.swim.system.build_swim`
returns and every integrator, study and check takes) and :class:`ServoModel` (the
position-controlled DC servo that drives a joint in torque mode).

The state, parameters and outputs are described in :mod:`symfish.swim.system`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.infra.errors import SimulationError
from symfish.model.fish import FishModel
from symfish.swim.control import HeadingController

__all__ = ["ServoModel", "SwimSystem"]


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
