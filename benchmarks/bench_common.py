"""Shared by the benchmarks: the machine line, the n-joint chain, and the floor kernels.

* :func:`machine_info` — nproc, usable cores, CPU model, its widest vector set, load and library
  versions;
* :func:`vector_isa` — the host CPU's widest vector instruction set;
* :func:`chain_model` — the paper fish's geometry generalised to n yaw joints;
* :func:`trig_floor`, :func:`state_floor` — what any batched inverse dynamics must at
  least evaluate (sin/cos of the angles) or read, evaluate and write (issue 22's floor).
"""

from __future__ import annotations

import os
import platform
from importlib import metadata

import casadi as ca

from symfish.compile.cache import host_cpu_field
from symfish.model import FishModel, load_model, parse_model

__all__ = ["machine_info", "vector_isa", "chain_model", "trig_floor", "state_floor"]


def vector_isa() -> str:
    """The host CPU's widest x86 vector set ("avx512f", "avx2", "avx", "sse2"), else its machine
    name. The compiled kernels' speed over their peers depends on it (AVX-512 has 32 vector
    registers to AVX2's 16, so a long swim step spills fewer values; the benchmarks page), so the
    benchmarks' machine lines name it."""
    flags = set(host_cpu_field("flags").split())
    return next((isa for isa in ("avx512f", "avx2", "avx", "sse2") if isa in flags), platform.machine())


def machine_info() -> dict[str, object]:
    """nproc, usable cores, CPU model, :func:`vector_isa`, current load and library versions."""
    info: dict[str, object] = {
        "nproc": os.cpu_count(),
        "cpu_model": host_cpu_field("model name") or "unknown",
        "vector_isa": vector_isa(),
        "python": platform.python_version(),
        "casadi": ca.__version__,
    }
    if hasattr(os, "sched_getaffinity"):
        info["usable_cores"] = len(os.sched_getaffinity(0))
    if hasattr(os, "getloadavg"):
        info["load_average_1min"] = round(os.getloadavg()[0], 2)  # other users of the cores
    for dist in ("pin", "adam-robotics", "numpy"):
        try:
            info[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            info[dist] = None
    return info


def chain_model(n: int) -> FishModel:
    """The paper fish's geometry generalised to n yaw joints (n + 1 equal body links)."""
    fish = load_model("paper_fish")
    head, body = fish.links[0], fish.links[1]
    servo = fish.joints[0].servo
    j0 = fish.joints[0]

    def link(i: int, src) -> dict:
        return {
            "name": f"link{i}",
            "mass_kg": src.mass_kg,
            "com_m": list(src.com_m),
            "inertia_kg_m2": list(src.inertia_kg_m2),
            "length_m": src.length_m,
            "centre_m": list(src.centre_m),
            "span_m": src.span_m,
            "volume_m3": src.volume_m3,
        }

    def joint(i: int) -> dict:
        return {
            "name": f"joint{i + 1}",
            "servo": servo.name,
            "theta_offset_rad": 0.0,
            "d_m": 0.0,
            "a_m": j0.a_m,
            "alpha_rad": 0.0,
            "angle_min_rad": -0.9,
            "angle_max_rad": 0.9,
            "calibration": vars(j0.calibration),
        }

    servo_table = {k: v for k, v in vars(servo).items() if k != "name"}
    water = {k: v for k, v in vars(fish.water).items() if k not in ("terms", "extra")}
    water.update(terms=list(fish.water.terms), **dict(fish.water.extra))  # the file's spelling of both
    return parse_model(
        {
            "model": {"name": f"chain{n}", "base": "planar"},
            "water": water,
            "servos": {servo.name: servo_table},
            "links": [link(0, head)] + [link(i + 1, body) for i in range(n)],
            "joints": [joint(i) for i in range(n)],
        }
    )


def trig_floor(model: FishModel) -> ca.Function:
    """Only the sin and cos of every angle (ψ, q1…qn) per state: the floor of any variant."""
    nq, first = model.n_q, model.n_base - 1
    q, dq, ddq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq), ca.SX.sym("ddq", nq)
    angles = q[first:]
    tau = ca.vertcat(q[:first], ca.sin(angles) * dq[first:] + ca.cos(angles) * ddq[first:])
    return ca.Function("trig_floor", [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"])


def state_floor(model: FishModel) -> ca.Function:
    """Reads every entry of q, q̇, q̈ and writes τ (nq) from the sin and cos of every angle: the I/O floor.

    ``τ_i = q_i + q̇_i + q̈_i`` for the base positions, ``sin(q_i) q̇_i + cos(q_i) q̈_i`` for
    the yaw and the joint angles: what any inverse dynamics of this chain must at least
    read, evaluate and write (issue 22's floor; :func:`trig_floor` leaves out the base
    positions' speeds and accelerations).
    """
    nq, first = model.n_q, model.n_base - 1
    q, dq, ddq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq), ca.SX.sym("ddq", nq)
    angles = q[first:]
    tau = ca.vertcat(q[:first] + dq[:first] + ddq[:first], ca.sin(angles) * dq[first:] + ca.cos(angles) * ddq[first:])
    return ca.Function("state_floor", [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"])
