"""A fish model as MJCF (MuJoCo): the URDF's chain with its floating base and servos.

Bodies nest like the URDF links (:mod:`symfish.interop.frames`): the head
body has DH frame 0; body i sits in body i-1 at ``F_{i-1} · Rz(θ0_i)``
(``pos``, ``quat``) with a ``hinge`` about its z axis, ``range`` from the
angle limits. ``inertial``: mass, COM ``F_i · com`` and ``fullinertia``
``Rx(α_i) I Rx(α_i)ᵀ`` (MuJoCo takes it in the body frame only). A box
geom of length × width × span shows each link (no contacts:
``contype = conaffinity = 0``; the inertia comes only from ``inertial``).

Root, from the model's base: **planar** — ``slide`` x, ``slide`` y and a
``hinge`` about z on the head: ``qpos = (x, y, ψ, q)``, symfish's own
coordinates; **6dof** — a ``freejoint``: ``qpos = (x, y, z, quaternion, q)``,
``qvel = (world linear velocity, body angular velocity, dq)``.

``<option>``: MuJoCo's fluid model where it has an equivalent —
``density`` = the water density, ``viscosity`` = its dynamic viscosity
``ρ · ν`` (unless given) — and gravity ``-g`` along z unless
``gravity=False``. ``<custom>``: everything else the model file says, one
``numeric`` or ``text`` field per key named ``symfish/<section>[/<name>]/<key>``
(:func:`symfish.interop.extension.flat_fields`): the whole ``[water]`` table,
the servos, each link's section extents, volume and centres (DH frame i),
each joint's servo, DH row and calibration. Actuators: one ``position``
actuator per servo, ``ctrlrange`` = the angle limits, ``forcerange`` =
± ``torque_limit_fraction · stall_torque`` unless ``force_limited=False``;
``kp`` defaults to that torque over 0.05 rad and ``kv`` to ``kp · 0.025 s``.

Same model and options → same bytes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from symfish.infra.atomic import atomic_write_text
from symfish.interop.extension import flat_fields, is_numeric, model_tables, toml_value
from symfish.interop.frames import (
    Pose,
    box_size,
    inertia_matrix,
    joint_placements,
    link_offsets,
    num,
    nums,
    quat_of,
)
from symfish.interop.urdf import header_comment
from symfish.model.fish import FishModel, Link

__all__ = ["mjcf_text", "write_mjcf", "ROOT_JOINTS"]

#: Names of the planar root joints, in qpos order.
ROOT_JOINTS = ("root_x", "root_y", "root_yaw")


def _body_content(body: ET.Element, link: Link, offset: Pose) -> None:
    I = offset.R @ inertia_matrix(link) @ offset.R.T  # MuJoCo: fullinertia in the body frame
    ET.SubElement(
        body,
        "inertial",
        pos=nums(offset.point(link.com_m)),
        mass=num(link.mass_kg),
        fullinertia=nums((I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])),
    )
    half = [s / 2 for s in box_size(link)]
    ET.SubElement(
        body,
        "geom",
        name=f"{link.name}_box",
        type="box",
        size=nums(half),
        pos=nums(offset.point(link.body_centre_m)),
        quat=nums(quat_of(offset.R)),
        contype="0",
        conaffinity="0",
    )


def _root(head: ET.Element, base: str) -> None:
    if base == "6dof":
        ET.SubElement(head, "freejoint", name="root")
        return
    for name, kind, axis in zip(ROOT_JOINTS, ("slide", "slide", "hinge"), ("1 0 0", "0 1 0", "0 0 1"), strict=True):
        ET.SubElement(head, "joint", name=name, type=kind, axis=axis)


def _custom(root: ET.Element, model: FishModel) -> None:
    custom = ET.SubElement(root, "custom")
    for name, value in flat_fields(model_tables(model)).items():
        if is_numeric(value):
            ET.SubElement(custom, "numeric", name=name, data=nums(value if isinstance(value, list) else [value]))
        else:
            ET.SubElement(custom, "text", name=name, data=toml_value(value))


def mjcf_text(
    model: FishModel,
    *,
    timestep_s: float = 1e-3,
    gravity: bool = True,
    viscosity_Pa_s: float | None = None,
    integrator: str | None = None,
    kp: float | None = None,
    kv: float | None = None,
    force_limited: bool = True,
    base: str | None = None,
) -> str:
    """MJCF text of the model (see the module docstring); ``base`` overrides the model's root."""
    base = base or model.base
    note = f"Root: {'freejoint' if base == '6dof' else 'slide x, slide y, hinge z'} on the head."
    root = ET.Element("mujoco", model=model.name)
    root.append(ET.Comment(header_comment(model, "MJCF", note)))
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    g = model.water.gravity_m_s2 if gravity else 0.0
    water = model.water
    if viscosity_Pa_s is None:
        viscosity_Pa_s = water.density_kg_m3 * water.kinematic_viscosity_m2_s
    option = {
        "timestep": num(timestep_s),
        "density": num(water.density_kg_m3),
        "viscosity": num(viscosity_Pa_s),
        "gravity": nums((0.0, 0.0, -g)),
    }
    if integrator:
        option["integrator"] = integrator
    ET.SubElement(root, "option", option)
    _custom(root, model)
    world = ET.SubElement(root, "worldbody")
    offsets = link_offsets(model)
    body = ET.SubElement(world, "body", name=model.links[0].name)
    _root(body, base)
    _body_content(body, model.links[0], offsets[0])
    for i, (joint, placement) in enumerate(zip(model.joints, joint_placements(model), strict=True)):
        body = ET.SubElement(
            body, "body", name=model.links[i + 1].name, pos=nums(placement.p), quat=nums(quat_of(placement.R))
        )
        ET.SubElement(
            body,
            "joint",
            name=joint.name,
            type="hinge",
            axis="0 0 1",
            range=nums((joint.angle_min_rad, joint.angle_max_rad)),
        )
        _body_content(body, model.links[i + 1], offsets[i + 1])
    actuators = ET.SubElement(root, "actuator")
    for joint in model.joints:
        limit = joint.servo.torque_limit_fraction * joint.servo.stall_torque_N_m
        gain = kp if kp is not None else limit / 0.05
        attrs = {
            "name": f"{joint.name}_servo",
            "joint": joint.name,
            "kp": num(gain),
            "kv": num(kv if kv is not None else gain * 0.025),
            "ctrlrange": nums((joint.angle_min_rad, joint.angle_max_rad)),
        }
        if force_limited:
            attrs["forcerange"] = nums((-limit, limit))
        ET.SubElement(actuators, "position", attrs)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def write_mjcf(model: FishModel, path: str | Path, **options) -> Path:
    """Write :func:`mjcf_text` (``options`` as there) atomically to ``path``; return the path."""
    return atomic_write_text(path, mjcf_text(model, **options))
