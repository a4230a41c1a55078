"""Optional cross-check: the same fish and joint motion in MuJoCo (timing and plumbing peer).

:func:`fish_mjcf` writes the planar fish as MJCF: slide x, slide y and a yaw
hinge on the head, one yaw hinge per joint, each link an ``<inertial>`` with
the model file's mass, COM and inertia plus a box geom of the link's length
and span. The joints follow the same ``joint_motion`` Function through stiff
position actuators (``kp``); :func:`mujoco_swim` precomputes the controls on
the 1 ms grid and runs ``mujoco.rollout`` (no Python loop per step).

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

from symfish.errors import MissingBackendError
from symfish.model import FishModel

__all__ = ["MujocoSwim", "fish_mjcf", "mujoco_swim"]


@dataclass(frozen=True)
class MujocoSwim:
    """MuJoCo rollout: times (s), head pose (N×3: x m, y m, yaw rad), mean speed (m/s), wall (s)."""

    t: np.ndarray
    pose: np.ndarray
    mean_velocity: np.ndarray
    wall_s: float
    fluid_model: str = "legacy inertia-box (density, viscosity)"


def _link_body(model: FishModel, i: int) -> tuple[float, str]:
    """(x offset of the body frame's link end, inertial + geom XML) for link i in MuJoCo frames."""
    link = model.links[i]
    shift = 0.0 if i == 0 else model.joints[i - 1].a_m  # DH frame i sits a_i behind joint i
    cx = link.com_m[0] + shift
    gx = link.centre_m[0] + shift
    ixx, iyy, izz = link.inertia_kg_m2[:3]
    half = link.length_m / 2
    width = max(link.span_m / 3, 0.01)
    return shift, (f'<inertial pos="{cx} {link.com_m[1]} {link.com_m[2]}" mass="{link.mass_kg}" '
                   f'diaginertia="{ixx} {iyy} {izz}"/>'
                   f'<geom type="box" size="{half} {width / 2} {link.span_m / 2}" pos="{gx} 0 0" '
                   f'contype="0" conaffinity="0"/>')


def fish_mjcf(model: FishModel, dt_s: float = 1e-3, kp: float = 12.0, kv: float = 0.3) -> str:
    """MJCF text of the planar fish with position actuators on every joint."""
    w = model.water
    _, head = _link_body(model, 0)
    xml = [f'<mujoco model="{model.name}"><option timestep="{dt_s}" density="{w.density_kg_m3}" '
           f'viscosity="0.0009" gravity="0 0 0" integrator="RK4"/><worldbody>'
           '<body name="head"><joint name="x" type="slide" axis="1 0 0"/>'
           '<joint name="y" type="slide" axis="0 1 0"/>'
           '<joint name="psi" type="hinge" axis="0 0 1"/>'
           + head]
    offset = 0.0
    for i in range(1, len(model.links)):
        _, inner = _link_body(model, i)
        xml.append(f'<body name="{model.links[i].name}" pos="{offset} 0 0">'
                   f'<joint name="{model.joints[i - 1].name}" type="hinge" axis="0 0 1"/>' + inner)
        offset = model.joints[i - 1].a_m
    xml.append("</body>" * len(model.links) + "</worldbody><actuator>")
    xml += [f'<position joint="{j.name}" kp="{kp}" kv="{kv}"/>' for j in model.joints]
    xml.append("</actuator></mujoco>")
    return "".join(xml)


def mujoco_swim(model: FishModel, motion: ca.Function, wave_params: np.ndarray,
                duration_s: float, dt_s: float = 1e-3) -> MujocoSwim:
    """Roll the MuJoCo fish out for ``duration_s`` with controls ``q_ref(t)`` from ``motion``."""
    try:
        import mujoco
        from mujoco import rollout
    except ImportError:
        raise MissingBackendError("MuJoCo is not installed: pip install mujoco") from None
    m = mujoco.MjModel.from_xml_string(fish_mjcf(model, dt_s))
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
    pose = state[0, :, 1:4]  # state = (time, qpos, qvel, ...): x, y, psi
    half = n // 2
    v = (pose[-1, :2] - pose[half, :2]) / (t[-1] - t[half])
    return MujocoSwim(t + dt_s, pose, v, wall)
