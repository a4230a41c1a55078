"""Optional cross-check: the same fish and joint motion in MuJoCo (timing and plumbing peer).

:func:`fish_mjcf` is the model's MJCF export (:func:`symfish.interop.mjcf.mjcf_text`)
with a planar root (slide x, slide y and a yaw hinge on the head), one
hinge per joint, each link's ``<inertial>`` from the model file (full
inertia, DH frames) and a box geom of its length and span. The joints follow
the same ``joint_motion`` Function through stiff position actuators (``kp``,
no torque limit: a tracking peer, not a servo model); :func:`mujoco_swim`
precomputes the controls on the 1 ms grid and runs ``mujoco.rollout`` (no
Python loop per step).

Fluid model: MuJoCo's **legacy inertia-box model** (``<option density
viscosity>``, no ``fluidshape``): quadratic drag and viscous resistance of
each body's equivalent inertia box. It has no added mass and no trailing-edge
term, so its speeds are not expected to match symfish's; MuJoCo 4.0's
``fluidshape="ellipsoid"`` model makes a 3-link undulating fish drift
tail-first whatever the wave direction (measured), so it is not used. The
check is that both swim forward in the same direction, and their wall times.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.infra.errors import MissingBackendError
from symfish.interop.mjcf import mjcf_text
from symfish.model.fish import FishModel

__all__ = ["MujocoSwim", "fish_mjcf", "mujoco_swim"]


@dataclass(frozen=True)
class MujocoSwim:
    """MuJoCo rollout: times (s), head pose (planar: N×3 x m, y m, yaw rad; 6-DOF: N×7 x, y, z m
    and the unit quaternion), mean velocity (m/s; x y, plus z on a 6-DOF base), wall (s)."""

    t: np.ndarray
    pose: np.ndarray
    mean_velocity: np.ndarray
    wall_s: float
    fluid_model: str = "legacy inertia-box (density, viscosity)"


def fish_mjcf(model: FishModel, dt_s: float = 1e-3, kp: float = 12.0, kv: float = 0.3, base: str = "planar") -> str:
    """MJCF text of the fish on a planar root (or, ``base="6dof"``, a free joint) with position
    actuators on every joint (no gravity)."""
    return mjcf_text(
        model,
        timestep_s=dt_s,
        gravity=False,
        viscosity_Pa_s=0.0009,
        integrator="RK4",
        kp=kp,
        kv=kv,
        force_limited=False,
        base=base,
    )


def mujoco_swim(
    model: FishModel,
    motion: ca.Function,
    wave_params: np.ndarray,
    duration_s: float,
    dt_s: float = 1e-3,
    base: str = "planar",
) -> MujocoSwim:
    """Roll the MuJoCo fish out for ``duration_s`` with controls ``q_ref(t)`` from ``motion``
    (``base="6dof"``: a free joint at the head, :func:`fish_mjcf`)."""
    try:
        import mujoco
        from mujoco import rollout
    except ImportError:
        raise MissingBackendError("MuJoCo is not installed: pip install mujoco") from None
    m = mujoco.MjModel.from_xml_string(fish_mjcf(model, dt_s, base=base))
    d = mujoco.MjData(m)
    n = int(round(duration_s / dt_s))
    t = dt_s * np.arange(n)
    q_ref = np.asarray(motion.map(n, "serial")(t[None, :], np.asarray(wave_params)[:, None])[0]).T
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state0, spec)
    ctrl = np.ascontiguousarray(q_ref[None, :, :])
    t0 = time.perf_counter()
    state, _ = rollout.rollout(m, d, state0[None, :], ctrl)
    wall = time.perf_counter() - t0
    dims = 2 if base == "planar" else 3
    pose = state[0, :, 1:4] if base == "planar" else state[0, :, 1:8]  # state = (time, qpos, qvel, ...)
    half = n // 2
    v = (pose[-1, :dims] - pose[half, :dims]) / (t[-1] - t[half])
    return MujocoSwim(t + dt_s, pose, v, wall)
