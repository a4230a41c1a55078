"""A sampled swim: the arrays of every output per sample, and its cut at a target.

Made by :func:`symfish.swim.samples.result_from_outputs` (:func:`symfish.swim.simulate.simulate`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from symfish.infra.errors import SimulationError

__all__ = ["SwimResult", "truncate_at_target"]


@dataclass(frozen=True)
class SwimResult:
    """A sampled swim. Arrays have one row per sample (``t`` in s).

    ``q``/``dq`` (N×nq: m, rad / m/s, rad/s), ``tau`` joint torques (N·m),
    ``Q`` hydrodynamic generalised forces, ``servo_power`` / ``water_power``
    (W), ``com`` and ``tip`` (m; N×2 (x, y) for a planar fish, N×3 (x, y, z)
    on a 6-DOF base), ``delta`` heading offset (rad),
    ``servo_work`` the positive servo work since the start (J), integrated
    at the simulation rate. ``meta`` names the model, mode, method and step.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    Q: np.ndarray
    servo_power: np.ndarray
    water_power: np.ndarray
    com: np.ndarray
    tip: np.ndarray
    delta: np.ndarray
    n_base: int = 3
    meta: dict = field(default_factory=dict, compare=False)
    servo_work: np.ndarray | None = None

    @property
    def xy(self) -> np.ndarray:
        """The centre of mass seen from above (N×2, m: x, y); :attr:`com` is the full path."""
        return self.com[:, :2]

    @property
    def xyz(self) -> np.ndarray:
        """The centre of mass in 3-D (N×3, m); z = 0 for a planar fish."""
        return self.com if self.com.shape[1] == 3 else np.c_[self.com, np.zeros(len(self.com))]

    @property
    def heading(self) -> np.ndarray:
        """Head yaw ψ (rad) per sample."""
        return self.q[:, self.n_base - 1] if self.n_base == 3 else self.q[:, 3]

    @property
    def attitude(self) -> np.ndarray:
        """Head yaw, pitch, roll (ψ, θ, φ; rad) per sample (N×3; pitch and roll 0 for a planar fish)."""
        if self.n_base == 3:
            return np.c_[self.heading, np.zeros((len(self.t), 2))]
        return self.q[:, 3:6]

    def mean_velocity(self, t_from: float) -> np.ndarray:
        """Mean COM velocity (m/s; x y, plus z on a 6-DOF base) from time ``t_from`` to the end."""
        i = int(np.searchsorted(self.t, t_from))
        if i >= len(self.t) - 1:
            raise SimulationError(f"no samples after t = {t_from} s")
        return (self.com[-1] - self.com[i]) / (self.t[-1] - self.t[i])


def truncate_at_target(result: SwimResult, target: tuple[float, ...], radius_m: float) -> tuple[SwimResult, bool]:
    """The swim up to the first sample within ``radius_m`` of ``target``, and whether it arrived.

    A 2-D target (x, y) is compared with the COM seen from above; a 3-D one with its 3-D path.
    """
    tgt = np.asarray(target, dtype=float)
    d = np.linalg.norm((result.xyz if tgt.size == 3 else result.xy) - tgt, axis=1)
    hit = np.flatnonzero(d <= radius_m)
    if hit.size == 0:
        return result, False
    n = int(hit[0]) + 1
    arrays = {
        k: getattr(result, k)[:n]
        for k in ("t", "q", "dq", "tau", "Q", "servo_power", "water_power", "com", "tip", "delta")
    }
    work = None if result.servo_work is None else result.servo_work[:n]
    return SwimResult(**arrays, n_base=result.n_base, meta=dict(result.meta), servo_work=work), True
