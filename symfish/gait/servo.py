"""Servo check: does a gait stay inside every joint's servo and joint limits (SPEC §5)?

Limits, each as the fraction of it used (1 = at the limit), per sample:

* ``angle``: ``q / angle_max`` for q ≥ 0, ``q / angle_min`` for q < 0;
* ``speed``: ``|q̇| / ω_noload``;
* ``envelope`` (``envelope="torque-speed"``): the DC-motor torque–speed line
  ``|τ| ≤ τ_stall (1 − |q̇|/ω_noload)``, used as ``|τ|/τ_stall + |q̇|/ω_noload``
  (the same inequality, finite everywhere);
* ``torque`` (``envelope="flat"``): ``|τ| / (torque_limit_fraction · τ_stall)``.

The check passes when every fraction stays ≤ 1 (+1e-9). For each joint it
reports the peaks, the largest fraction of each limit (its *usage*; the
margin is ``1 − usage``), the limit that binds (largest usage) and the times
at which each limit is exceeded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from symfish.gait.gait import Gait
from symfish.gait.options import ENVELOPES
from symfish.gait.torques import Torques
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel

__all__ = ["JointCheck", "ServoCheck", "check_servos", "ENVELOPES"]

_TOL = 1e-9


@dataclass(frozen=True)
class JointCheck:
    """One joint: peaks (rad, rad/s, N·m), usage per limit (fraction), violation times (s)."""

    name: str
    peak_angle_rad: float
    peak_speed_rad_s: float
    peak_torque_N_m: float
    usage: dict[str, float]
    violations: dict[str, np.ndarray] = field(repr=False)

    @property
    def binding(self) -> str:
        """The limit with the largest usage."""
        return max(self.usage, key=lambda k: self.usage[k])

    @property
    def margin(self) -> float:
        """``1 − max usage``: negative when a limit is exceeded."""
        return 1.0 - self.usage[self.binding]

    @property
    def violated(self) -> tuple[str, ...]:
        """Names of the limits exceeded at some sample."""
        return tuple(k for k, v in self.violations.items() if v.size)

    @property
    def passed(self) -> bool:
        """True when no limit is exceeded."""
        return not self.violated


@dataclass(frozen=True)
class ServoCheck:
    """The check of every joint; ``envelope`` "torque-speed" or "flat"; gait length and step (s)."""

    envelope: str
    joints: tuple[JointCheck, ...]
    duration_s: float
    sample_dt_s: float

    @property
    def passed(self) -> bool:
        """True when every joint passes."""
        return all(j.passed for j in self.joints)

    def joint(self, name: str) -> JointCheck:
        """The check of joint ``name``; GaitError for an unknown joint."""
        for j in self.joints:
            if j.name == name:
                return j
        raise GaitError(
            f"unknown joint {name!r}", [BadValue("joint", name, "one of " + ", ".join(j.name for j in self.joints))]
        )

    def report(self) -> str:
        """A plain-text table: peaks, usage of each limit, binding limit, violations."""
        kinds = list(self.joints[0].usage) if self.joints else []
        head = (
            f"{'joint':<12}{'|q| rad':>9}{'|dq| rad/s':>12}{'|tau| N.m':>11}"
            + "".join(f"{k + ' %':>12}" for k in kinds)
            + f"  {'binds':<10}result"
        )
        lines = [
            f"servo check ({self.envelope} envelope): " + ("PASSED" if self.passed else "FAILED"),
            head,
            "-" * len(head),
        ]
        for j in self.joints:
            usage = "".join(f"{100 * j.usage[k]:>12.1f}" for k in kinds)
            result = (
                "ok"
                if j.passed
                else "exceeds " + ", ".join(f"{k} at {_spans(j.violations[k], self.sample_dt_s)}" for k in j.violated)
            )
            lines.append(
                f"{j.name:<12}{j.peak_angle_rad:>9.3f}{j.peak_speed_rad_s:>12.3f}"
                f"{j.peak_torque_N_m:>11.3f}{usage}  {j.binding:<10}{result}"
            )
        return "\n".join(lines)


def _spans(times: np.ndarray, dt: float) -> str:
    """'0.120–0.180, 0.570–0.630 s (+1 more; 183 samples)': the first runs of violation."""
    breaks = np.flatnonzero(np.diff(times) > 1.5 * dt)
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [times.size - 1]])
    runs = [f"{times[a]:.3f}–{times[b]:.3f}" for a, b in zip(starts[:2], ends[:2], strict=True)]
    more = f"+{starts.size - 2} more; " if starts.size > 2 else ""
    return f"{', '.join(runs)} s ({more}{times.size} samples)"


def _usage(model: FishModel, gait: Gait, tau: np.ndarray, envelope: str) -> list[dict[str, np.ndarray]]:
    out = []
    for i, joint in enumerate(model.joints):
        q, dq, tq = gait.q[:, i], np.abs(gait.dq[:, i]), np.abs(tau[:, i])
        s = joint.servo
        angle = np.where(q >= 0, q / joint.angle_max_rad, q / joint.angle_min_rad)
        u = {"angle": angle, "speed": dq / s.no_load_speed_rad_s}
        if envelope == "torque-speed":
            u["envelope"] = tq / s.stall_torque_N_m + dq / s.no_load_speed_rad_s
        else:
            u["torque"] = tq / (s.torque_limit_fraction * s.stall_torque_N_m)
        out.append(u)
    return out


def check_servos(model: FishModel, gait: Gait, torques: Torques | None, envelope: str = "torque-speed") -> ServoCheck:
    """Check ``gait`` and its ``torques`` against ``model``'s servo and joint limits.

    ``torques=None`` checks the kinematic limits only (torque taken as 0).
    """
    problems = []
    if envelope not in ENVELOPES:
        problems.append(BadValue("envelope", envelope, f"one of {ENVELOPES}"))
    names = tuple(j.name for j in model.joints)
    if gait.joint_names != names:
        problems.append(BadValue("gait.joint_names", gait.joint_names, f"the model's joints {names}"))
    if torques is not None and (torques.tau.shape != gait.q.shape or not np.array_equal(torques.t, gait.t)):
        problems.append(BadValue("torques", torques.tau.shape, f"computed on this gait {gait.q.shape}"))
    if problems:
        raise GaitError("cannot check servos", problems)
    tau = np.zeros(gait.q.shape) if torques is None else torques.tau
    joints = []
    for i, u in enumerate(_usage(model, gait, tau, envelope)):
        joints.append(
            JointCheck(
                name=names[i],
                peak_angle_rad=float(np.abs(gait.q[:, i]).max()),
                peak_speed_rad_s=float(np.abs(gait.dq[:, i]).max()),
                peak_torque_N_m=float(np.abs(tau[:, i]).max()),
                usage={k: float(v.max()) for k, v in u.items()},
                violations={k: gait.t[v > 1 + _TOL] for k, v in u.items()},
            )
        )
    return ServoCheck(envelope, tuple(joints), gait.duration_s, gait.duration_s / gait.n_samples)
