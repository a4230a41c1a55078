"""URDF serial chain → symfish model file (TOML), with every assumption written down.

:func:`import_urdf` reads the chain (:mod:`symfish.interop.urdf_read`), fits
standard DH rows to its joint axes (:mod:`symfish.interop.dh_fit`) and moves
each body's mass, COM and inertia into its DH frame. Joint angles are the
URDF's (same axis direction, zero at the URDF's zero). symfish's base
coordinates are the pose of DH frame 0, fixed in the root link at
:attr:`ImportedModel.base_frame` (identity when joint 1 turns about the root's
+z through its origin, e.g. for any URDF symfish exported); the file's header
states it.

A URDF symfish wrote carries the symfish extension
(:mod:`symfish.interop.urdf_ext`): its water, servos, calibrations, base and
link sections are taken as written and its DH rows when they reproduce the
URDF's joint axes and boxes (:func:`symfish.interop.import_ext.stored_rows`),
so export → import gives the model file back.

What the file does not hold is filled with placeholders, each marked
``# ASSUMPTION`` in the file and listed, field by field, in
:attr:`ImportedModel.assumptions`: water (fresh water, the bundled fish's
coefficients), calibration (1500 µs neutral, 572.96 µs/rad), servo voltage and
mass, ``torque_limit_fraction`` 0.5 (stall torque = 2 × URDF effort; a missing
effort or velocity takes the HS-5646WP's), the base (planar) and — for a link
without a box visual/collision — its length, centre, span 0 (no water forces
on it), width and volume mass / density (neutrally buoyant). A link with a box
gets length, width, span and centre from the box (edges along the DH frame's
x, y and z); its volume (the box's) and centre of buoyancy (the box centre)
are listed as assumed.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symfish.derive.options import BASES
from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import BadValue, ModelError
from symfish.infra.guard import guarded
from symfish.interop.dh_fit import DhRow, dh_frames, fit_dh
from symfish.interop.extension import ModelTables
from symfish.interop.frames import Pose, num, rpy_of
from symfish.interop.import_ext import ext_servos, joint_extra, stored_rows, water_fields
from symfish.interop.model_toml import Field, model_toml
from symfish.interop.urdf_ext import read_urdf_extension
from symfish.interop.urdf_read import UrdfBody, UrdfChain, UrdfJoint, read_urdf_chain
from symfish.model.fish import FishModel
from symfish.model.read import parse_model
from symfish.water.catalogue import CORE

__all__ = ["ImportedModel", "import_urdf", "write_imported", "PLACEHOLDER_WATER", "PLACEHOLDER_SERVO"]

#: fresh water and today's terms' coefficients at their records' defaults (:data:`symfish.water.catalogue.CORE`)
PLACEHOLDER_WATER = {
    "density_kg_m3": 1000.0,
    "gravity_m_s2": 9.81,
    **{s.key: s.default for s in CORE if s.key != "trailing_edge_scale"},
}
PLACEHOLDER_SERVO = {"stall_torque_N_m": 1.108, "no_load_speed_rad_s": 5.24}  # HS-5646WP
_CALIBRATION = {
    "neutral_us": 1500,
    "us_per_rad": 572.96,
    "direction": 1,
    "min_us": 900,
    "max_us": 2100,
    "deadband_us": 3,
}
_FRACTION = 0.5


@dataclass(frozen=True)
class ImportedModel:
    """An imported model: the TOML text, the parsed model, what was assumed, frame 0 in the root."""

    text: str
    model: FishModel
    assumptions: tuple[str, ...]
    base_frame: Pose
    root_link: str
    source: str


def _inertial_fields(body: UrdfBody, frame: Pose, file: str) -> dict[str, Field]:
    if body.mass_kg <= 0:
        raise ModelError(
            f"cannot import URDF {file}",
            [
                BadValue(
                    f"link {body.name!r}.inertial.mass",
                    body.mass_kg,
                    f"symfish needs a mass > 0 per moving body (links merged: {body.links})",
                    file,
                )
            ],
        )
    I = frame.R.T @ body.inertia_kg_m2 @ frame.R
    fields: dict[str, Field] = {
        "name": Field(body.name),
        "mass_kg": Field(body.mass_kg),
        "com_m": Field([float(v) for v in frame.inverse().point(body.com_m)]),
        "inertia_kg_m2": Field([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]),
    }
    if len(body.links) > 1:
        fields["name"] = Field(body.name, f"merged across fixed joints: {', '.join(body.links)}")
    return fields


def _geometry(
    body: UrdfBody, frame: Pose, default_length: float, density: float
) -> tuple[dict[str, Field], dict[str, str]]:
    """The link's section, volume and centres from its box (or placeholders), and what was assumed."""
    inv = frame.inverse()
    if body.box is not None:
        box_frame, size = body.box
        A = np.abs(frame.R.T @ box_frame.R)  # box edges projected on the DH axes
        return (
            {
                "length_m": Field(float(A[0] @ size)),
                "centre_m": Field([float(v) for v in inv.point(box_frame.p)]),
                "span_m": Field(float(A[2] @ size)),
                "width_m": Field(float(A[1] @ size)),
                "volume_m3": Field(float(np.prod(size)), "ASSUMPTION: the box's volume"),
            },
            {"volume_m3": "the box's volume", "buoyancy_centre_m": "the box's centre"},
        )
    why = "no box visual/collision in the URDF"
    com = [float(v) for v in inv.point(body.com_m)]
    return (
        {
            "length_m": Field(max(default_length, 1e-3), f"ASSUMPTION ({why}): joint-to-joint distance"),
            "centre_m": Field(com, "ASSUMPTION: at the COM"),
            "span_m": Field(0.0, "ASSUMPTION: 0 = no water forces on this link; set the body depth"),
            "volume_m3": Field(body.mass_kg / density, "ASSUMPTION: neutrally buoyant, mass / density"),
        },
        {
            "length_m": f"joint-to-joint distance ({why})",
            "centre_m": "the COM",
            "span_m": "0 (no water forces)",
            "width_m": "the span",
            "volume_m3": "mass / density (neutral)",
            "buoyancy_centre_m": "the centre",
        },
    )


def _ext_geometry(ext: ModelTables | None, name: str) -> dict[str, Field] | None:
    table = None if ext is None else ext.links.get(name)
    if table is None or not all(k in table for k in ("length_m", "centre_m", "span_m", "volume_m3")):
        return None
    return {k: Field(v) for k, v in table.items()}


def _limits(joint: UrdfJoint, file: str, notes: list[str]) -> tuple[Field, Field]:
    if joint.lower_rad > 0 or joint.upper_rad < 0:
        raise ModelError(
            f"cannot import URDF {file}",
            [
                BadValue(
                    f"joint {joint.name!r}.limit",
                    [joint.lower_rad, joint.upper_rad],
                    "symfish needs lower <= 0 <= upper (the zero angle is the servo's neutral)",
                    file,
                )
            ],
        )
    out = []
    for value, bound in ((joint.lower_rad, -math.pi), (joint.upper_rad, math.pi)):
        if abs(value) > math.pi:
            notes.append(f"joint {joint.name!r}: limit {value} rad clipped to {bound:.6g}")
            out.append(Field(bound, f"ASSUMPTION: URDF limit {value} clipped to ±π"))
        else:
            out.append(Field(value))
    return out[0], out[1]


def _servo_key(joint: UrdfJoint) -> tuple[float, float, bool]:
    if joint.effort_N_m > 0 and joint.velocity_rad_s > 0:
        return joint.effort_N_m / _FRACTION, joint.velocity_rad_s, False
    return PLACEHOLDER_SERVO["stall_torque_N_m"], PLACEHOLDER_SERVO["no_load_speed_rad_s"], True


def _servos(chain: UrdfChain, notes: list[str]) -> tuple[dict[str, dict[str, Field]], list[str]]:
    notes.append(f"servos: voltage 6 V, mass 0 kg, torque_limit_fraction {_FRACTION} (stall = effort / {_FRACTION})")
    names: dict[tuple[float, float, bool], str] = {}
    per_joint = []
    for joint in chain.joints:
        key = _servo_key(joint)
        if key not in names:
            names[key] = "placeholder_servo" if key[2] else f"servo{len(names) + 1}"
        per_joint.append(names[key])
        if key[2]:
            notes.append(f"joint {joint.name!r}: no effort/velocity in the URDF, HS-5646WP figures used")
    tables = {}
    for (stall, speed, placeholder), name in names.items():
        note = "ASSUMPTION: HS-5646WP" if placeholder else f"ASSUMPTION: URDF effort / {_FRACTION}"
        tables[name] = {
            "stall_torque_N_m": Field(stall, note),
            "no_load_speed_rad_s": Field(speed, None if not placeholder else note),
            "voltage_V": Field(6.0, "ASSUMPTION"),
            "mass_kg": Field(0.0, "ASSUMPTION: in the link masses"),
            "torque_limit_fraction": Field(_FRACTION, "ASSUMPTION"),
        }
    return tables, per_joint


def _joint_fields(
    joint: UrdfJoint, row: DhRow, servo: str, file: str, notes: list[str], ext: ModelTables | None
) -> dict[str, Field]:
    lo, hi = _limits(joint, file, notes)
    fields = {
        "name": Field(joint.name),
        "servo": Field(servo),
        "theta_offset_rad": Field(row.theta_offset_rad),
        "d_m": Field(row.d_m),
        "a_m": Field(row.a_m),
        "alpha_rad": Field(row.alpha_rad),
        "angle_min_rad": lo,
        "angle_max_rad": hi,
    }
    extra = joint_extra(ext, joint.name)  # the calibration and any other key of the extension
    if "calibration" not in extra:
        note = "ASSUMPTION: placeholder calibration, calibrate the servo"
        extra["calibration"] = {k: Field(v, note if k == "neutral_us" else None) for k, v in _CALIBRATION.items()}
        notes.append(f"joint {joint.name!r}: calibration = placeholder pulses (1500 us neutral, 572.96 us/rad)")
    return {**fields, **extra}


def _links(
    chain: UrdfChain,
    rows: list[DhRow],
    frames: list[Pose],
    ext: ModelTables | None,
    use_geometry: bool,
    density: float,
    notes: list[str],
) -> list[dict[str, Field]]:
    links = []
    for k, body in enumerate(chain.bodies):
        fields = _inertial_fields(body, frames[k], chain.file)
        stored = _ext_geometry(ext, body.name) if use_geometry else None
        if stored is None:
            # link k joins axis k to axis k+1: row k's offsets (the head and the last link: 2 × COM reach)
            length = float(np.hypot(rows[k - 1].a_m, rows[k - 1].d_m)) if 1 <= k < len(rows) else 0.0
            stored, assumed = _geometry(body, frames[k], length or 2 * _reach(frames[k], body), density)
            notes.append(f"link {body.name!r}: " + "; ".join(f"{key} = {what}" for key, what in assumed.items()))
        links.append({**fields, **stored})
    return links


def import_urdf(path: str | Path, base: str | None = None) -> ImportedModel:
    """Import a URDF serial chain of revolute joints as a symfish model (see the module docstring).

    ``base``: "planar" or "6dof"; ``None`` takes the symfish extension's, else "planar".
    """
    if base is not None and base not in BASES:
        raise ModelError(f"unknown base {base!r}: one of {', '.join(BASES)}")
    with guarded(ModelError, str(path), "a URDF chain symfish can import"):  # no NumPy warning escapes
        return _import(read_urdf_chain(path), read_urdf_extension(path), base)


def _import(chain: UrdfChain, ext: ModelTables | None, base: str | None) -> ImportedModel:
    notes: list[str] = []
    if base is None:
        base = (ext.model.get("base") if ext is not None else None) or "planar"
        if ext is None:
            notes.append("base: planar (a URDF has no floating base; --base 6dof for a 6-DOF one)")
    last_box = chain.bodies[-1].box
    frame0, rows = fit_dh(
        [j.point_m for j in chain.joints], [j.axis for j in chain.joints], None if last_box is None else last_box[0].R
    )
    stored, why = stored_rows(ext, chain, frame0)
    if why:
        notes.append(why)
    rows = stored or rows
    frames = dh_frames(frame0, rows)
    water, more = water_fields(ext, PLACEHOLDER_WATER)
    notes += more
    links = _links(chain, rows, frames, ext, stored is not None, float(water["density_kg_m3"].value), notes)
    servos, per_joint = ext_servos(ext, chain, notes) or _servos(chain, notes)
    joints = [
        _joint_fields(j, r, s, chain.file, notes, ext) for j, r, s in zip(chain.joints, rows, per_joint, strict=True)
    ]
    description = (
        ext.model.get("description") if ext is not None else None
    ) or f"imported from {Path(chain.file).name} by symfish import-model"
    text = model_toml(
        _header(chain, base, frame0, ext is not None, stored is not None),
        {"name": Field(chain.name), "description": Field(description), "base": Field(base)},
        water,
        servos,
        links,
        joints,
        {} if ext is None else {n: {k: Field(v) for k, v in t.items()} for n, t in ext.tables.items()},
    )
    model = parse_model(tomllib.loads(text), f"<imported from {chain.file}>")
    tilt = math.acos(max(-1.0, min(1.0, float(frame0.R[2, 2]))))
    if base == "planar" and tilt > 1e-9:
        notes.append(
            f"planar base: the swimming plane is DH frame 0's x-y plane, tilted {tilt:.6g} rad "
            f"from root link {chain.root_link!r}'s x-y plane (joint 1's axis is not the root's +z)"
        )
    return ImportedModel(text, model, tuple(notes), frame0, chain.root_link, chain.file)


def _reach(frame: Pose, body: UrdfBody) -> float:
    """Distance (m) from the body's joint axis point (its DH origin) to its COM."""
    return float(np.linalg.norm(body.com_m - frame.p))


def _header(chain: UrdfChain, base: str, frame0: Pose, extension: bool, stored: bool) -> list[str]:
    rows = (
        "DH rows from the symfish extension (they reproduce the URDF's joint axes and boxes)."
        if stored
        else "DH rows fitted to the joint axes (common normals)."
    )
    return [
        f"Imported by symfish import-model from {Path(chain.file).name} (robot {chain.name!r}).",
        f"Joint angles are the URDF's. {rows}",
        *(["Water, servos, calibration and link sections from its symfish extension."] if extension else []),
        f"Base ({base}): the pose of DH frame 0, which sits in root link {chain.root_link!r} at",
        f"  xyz = [{', '.join(num(v) for v in frame0.p)}] m,",
        f"  rpy = [{', '.join(num(v) for v in rpy_of(frame0.R))}] rad (URDF roll, pitch, yaw).",
        "Values marked ASSUMPTION are placeholders the URDF does not hold: check them before use.",
    ]


def write_imported(result: ImportedModel, out: str | Path) -> Path:
    """Write the imported model's TOML atomically; return the path."""
    return atomic_write_text(out, result.text)
