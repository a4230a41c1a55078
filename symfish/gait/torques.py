"""Joint torques of a gait: inverse dynamics (eq 3) with the head on a prescribed path.

The head is held on its mean path: the base pose follows a steady straight
swim along the world x axis at ``forward_speed_m_s`` (``x = U t``, all other
base coordinates, velocities and accelerations 0; ``U = 0`` holds it still),
while the joints follow the gait. Then for every sample

``τ_servo = ID(q, q̇, q̈) − Q_hydro(q, q̇)`` (joint rows),

where ``ID`` is the compiled ``inverse_dynamics`` (rigid links plus each
link's entrained-water added mass, the ideal-fluid reactive load) and
``Q_hydro`` the generalised force of :func:`symfish.water.hydro.build_hydro`
(trailing-edge reactive force, normal drag, skin friction) that the water
exerts, which the servos must overcome. The base rows of the same sum are the
force and moment an external holder would need to keep the head on its path
(``base_force``): in free swimming they are not zero, and the head recoils —
a gait-level simplification stated here once.

All samples are evaluated in one mapped CasADi call (no Python loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.build import build_dynamics
from symfish.compile.functionset import Dynamics
from symfish.gait.gait import Gait
from symfish.infra.caches import Memo
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.water.hydro import HydroOptions, build_hydro

__all__ = ["Torques", "gait_torques", "prescribed_states"]

_HYDRO: Memo[ca.Function] = Memo("gait hydrodynamics", 16)  #: per (model, dynamics, options)


@dataclass(frozen=True)
class Torques:
    """Servo torques along a gait.

    ``t`` (N,) s; ``tau`` (N, n) N·m, the servo torque of each joint;
    ``tau_inertial`` (N, n) N·m, its inverse-dynamics part (links + added
    mass); ``tau_hydro`` (N, n) N·m, the part that overcomes the resistive and
    trailing-edge loads (``tau = tau_inertial + tau_hydro``); ``base_force``
    (N, n_base) N and N·m, the generalised force holding the head on its path;
    ``forward_speed_m_s`` U; ``hydro`` whether the hydrodynamic load is in.
    """

    t: np.ndarray
    tau: np.ndarray
    tau_inertial: np.ndarray
    tau_hydro: np.ndarray
    base_force: np.ndarray
    joint_names: tuple[str, ...]
    forward_speed_m_s: float
    hydro: bool

    def __post_init__(self) -> None:
        for name in ("t", "tau", "tau_inertial", "tau_hydro", "base_force"):
            array = np.array(getattr(self, name))
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def peak_N_m(self) -> np.ndarray:
        """Peak |τ| per joint (N·m)."""
        return np.abs(self.tau).max(axis=0)


def prescribed_states(
    gait: Gait, n_base: int, forward_speed_m_s: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """States ``(q, dq, ddq)``, ``(nq, N)`` arrays: base on its path, joints from the gait."""
    N = gait.n_samples
    base_q, base_dq = np.zeros((n_base, N)), np.zeros((n_base, N))
    base_q[0] = forward_speed_m_s * gait.t
    base_dq[0] = forward_speed_m_s
    q = np.vstack([base_q, gait.q.T])
    dq = np.vstack([base_dq, gait.dq.T])
    ddq = np.vstack([np.zeros((n_base, N)), gait.ddq.T])
    return q, dq, ddq


def _hydro_function(model: FishModel, dyn: Dynamics, options: HydroOptions) -> ca.Function:
    key = (model.sha256 or repr(model), dyn.model_name, options)
    return _HYDRO.get(key, lambda: build_hydro(model, dyn, options))


def gait_torques(
    model: FishModel,
    gait: Gait,
    forward_speed_m_s: float = 0.0,
    hydro: bool | HydroOptions = True,
    dynamics: Dynamics | None = None,
) -> Torques:
    """Servo torques (N·m) of ``gait`` with the head on a steady path at U m/s.

    ``hydro``: True (default :class:`~symfish.water.hydro.HydroOptions`), options,
    or False for the added-mass-only load already in the dynamics.
    ``dynamics``: compiled dynamics to use (default ``build_dynamics(model)``,
    with water added mass; pass ``build_dynamics(model, water=False)`` for the
    bare rigid chain).
    """
    if not (isinstance(forward_speed_m_s, (int, float)) and math.isfinite(forward_speed_m_s)):
        raise GaitError(
            "invalid forward speed", [BadValue("forward_speed_m_s", forward_speed_m_s, "finite number (m/s)")]
        )
    dyn = dynamics or build_dynamics(model)
    if gait.n_joints != dyn.n_joints or gait.joint_names != tuple(j.name for j in model.joints):
        raise GaitError(
            "the gait does not belong to this model",
            [
                BadValue(
                    "gait.joint_names",
                    gait.joint_names,
                    "the model's joints: " + ", ".join(j.name for j in model.joints),
                )
            ],
        )
    nb, N = dyn.n_base, gait.n_samples
    q, dq, ddq = prescribed_states(gait, nb, float(forward_speed_m_s))
    total = np.asarray(dyn.inverse_dynamics.map(N)(q, dq, ddq))
    if hydro is not False:
        options = hydro if isinstance(hydro, HydroOptions) else HydroOptions()
        load = np.asarray(_hydro_function(model, dyn, options).map(N)(q, dq))
    else:
        load = np.zeros_like(total)
    servo = total - load
    if not np.isfinite(servo).all():
        raise GaitError("non-finite torques", [BadValue("gait", gait.method, "finite states")])
    return Torques(
        gait.t,
        servo[nb:].T,
        total[nb:].T,
        -load[nb:].T,
        servo[:nb].T,
        gait.joint_names,
        float(forward_speed_m_s),
        hydro is not False,
    )
