"""How the URDF importer uses the symfish extension (:mod:`symfish.interop.urdf_ext`).

The extension's DH rows are used when they reproduce the URDF itself: each
frame i-1 they give has its z axis on joint i's axis, and each link's box
sits in its DH frame at the extension's ``centre_m`` (the middle of its
``length_m`` when a ``wetted_length_m`` puts the water on part of it; within
:data:`MATCH_TOL`). Then the link tables (frame-bound: extents, centres) apply
as written. Otherwise (a URDF edited after export) the rows are fitted, the
frame-bound link data are dropped and :func:`stored_rows` says why.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from symfish.infra.errors import BadValue, ModelError
from symfish.interop.dh_fit import DhRow, dh_frames
from symfish.interop.extension import ModelTables
from symfish.interop.frames import Pose
from symfish.interop.model_toml import Field
from symfish.interop.urdf_read import UrdfChain

__all__ = ["MATCH_TOL", "stored_rows", "ROW_KEYS", "water_fields", "ext_servos", "joint_extra"]

#: Largest difference (m, and rad-sized matrix entries) between the extension and the URDF.
MATCH_TOL = 1e-9
#: The DH row's keys in ``<symfish:joint>``.
ROW_KEYS = ("theta_offset_rad", "d_m", "a_m", "alpha_rad")


def _row(ext: ModelTables, name: str, file: str) -> DhRow | None:
    table = ext.joints.get(name, {})
    if not all(k in table for k in ROW_KEYS):
        return None
    values = [table[k] for k in ROW_KEYS]
    for key, v in zip(ROW_KEYS, values, strict=True):
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ModelError(
                f"cannot import URDF {file}",
                [BadValue(f"joint {name!r}.symfish:joint.{key}", v, "must be a number", file)],
            )
    return DhRow(*(float(v) for v in values))


def _mismatch(chain: UrdfChain, frames: list[Pose], ext: ModelTables) -> str | None:
    for frame, joint in zip(frames, chain.joints, strict=False):
        z = frame.R[:, 2]
        if (
            np.linalg.norm(z - joint.axis) > MATCH_TOL
            or np.linalg.norm(np.cross(frame.p - joint.point_m, joint.axis)) > MATCH_TOL
        ):
            return f"joint {joint.name!r}'s axis"
    for frame, body in zip(frames, chain.bodies, strict=True):
        table = ext.links.get(body.name, {})
        centre = table.get("centre_m")
        if body.box is None or centre is None:
            continue
        if "wetted_length_m" in table and "length_m" in table:  # the box is the whole link's (Link.body_centre_m)
            centre = [table["length_m"] / 2.0, *centre[1:]]
        box = body.box[0]
        if np.max(np.abs(frame.R - box.R)) > MATCH_TOL or np.linalg.norm(frame.point(centre) - box.p) > MATCH_TOL:
            return f"link {body.name!r}'s box"
    return None


def stored_rows(ext: ModelTables | None, chain: UrdfChain, frame0: Pose) -> tuple[list[DhRow] | None, str | None]:
    """The extension's DH rows if they reproduce the URDF, else ``None`` and why (``None`` if no rows)."""
    if ext is None:
        return None, None
    rows = [_row(ext, j.name, chain.file) for j in chain.joints]
    if any(r is None for r in rows):
        return None, "symfish extension: not every joint has its DH row; rows fitted to the axes"
    mismatch = _mismatch(chain, dh_frames(frame0, rows), ext)  # type: ignore[arg-type]
    if mismatch is not None:
        return None, (
            f"symfish extension: its DH rows do not reproduce {mismatch} (URDF edited after "
            f"export?): rows fitted, the extension's link extents and centres not used"
        )
    return rows, None  # type: ignore[return-value]


def water_fields(ext: ModelTables | None, placeholder: dict[str, float]) -> tuple[dict[str, Field], list[str]]:
    """The ``[water]`` table: the extension's (every key), placeholders for what it lacks, and notes."""
    table = {} if ext is None else dict(ext.water)
    fields = {k: Field(v) for k, v in table.items()}
    missing = [k for k in placeholder if k not in table]
    for key in missing:
        fields[key] = Field(placeholder[key], "ASSUMPTION")
    if "source" not in fields:
        fields["source"] = Field("placeholder values written by symfish import-model")
    notes = (
        [
            f"water: {', '.join(missing)} = placeholders (fresh water, the bundled fish's coefficients)"
            + ("" if ext is not None else "; its other keys take the model format's defaults")
        ]
        if missing
        else []
    )
    return fields, notes


def ext_servos(
    ext: ModelTables | None, chain: UrdfChain, notes: list[str]
) -> tuple[dict[str, dict[str, Field]], list[str]] | None:
    """Servo tables and each joint's servo from the extension, or ``None`` when it lacks them."""
    if ext is None:
        return None
    names = [ext.joints.get(j.name, {}).get("servo") for j in chain.joints]
    if not all(isinstance(n, str) and n in ext.servos for n in names):
        return None
    for joint, name in zip(chain.joints, names, strict=True):
        servo = ext.servos[name]
        limit = servo.get("torque_limit_fraction", 0.0) * servo.get("stall_torque_N_m", 0.0)
        if not math.isclose(limit, joint.effort_N_m, rel_tol=1e-12) or not math.isclose(
            servo.get("no_load_speed_rad_s", 0.0), joint.velocity_rad_s, rel_tol=1e-12
        ):
            notes.append(
                f"joint {joint.name!r}: URDF effort/velocity ({joint.effort_N_m}, {joint.velocity_rad_s}) "
                f"differ from servo {name!r} of the symfish extension; the extension's servo kept"
            )
    used = dict.fromkeys(names)
    return {n: {k: Field(v) for k, v in ext.servos[n].items()} for n in used}, names  # type: ignore[misc]


def joint_extra(ext: ModelTables | None, name: str) -> dict[str, Any]:
    """A joint's extension keys beyond its servo and DH row: ``calibration`` (a table of Fields) and others."""
    table = {} if ext is None else ext.joints.get(name, {})
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key in ROW_KEYS or key == "servo":
            continue
        out[key] = {k: Field(v) for k, v in value.items()} if isinstance(value, dict) else Field(value)
    return out
