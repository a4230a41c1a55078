"""Position-controlled DC-motor servos driving a swim's joints (torque mode)."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from symfish.model.fish import FishModel

__all__ = ["ENVELOPES", "ServoModel"]

#: how a servo's motor limits the torque its position loop asks (:class:`ServoModel`)
ENVELOPES = ("dc", "envelope", "flat")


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
