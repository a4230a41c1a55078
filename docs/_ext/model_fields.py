"""The model file's fields as :func:`symfish.model.parse_model` reads them, and what each means.

:func:`reader_fields` parses a model that uses every optional field (the
bundled paper fish plus a section width, a centre of buoyancy, markers, every
optional water term and both friction laws) through a :class:`Reader` that
records each call: which field, read as what, within which range, with which
default. :data:`MEANING` says what each field is; :class:`ModelFieldsDirective`
joins the two into the table on the model-format page and warns about a field
on one side only.
"""

from __future__ import annotations

import copy
import re
import tomllib
from contextlib import contextmanager
from dataclasses import dataclass, field

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

__all__ = ["MEANING", "Field", "reader_fields", "ModelFieldsDirective"]

LOG = logging.getLogger(__name__)

#: What each field means (the reader says its type, range and default). Keys: field paths with
#: ``[]`` for an array index and ``NAME`` for a servo's name.
MEANING: dict[str, str] = {
    "model": "The model's identity.",
    "model.name": "Name used in outputs, caches and provenance.",
    "model.description": "One line shown by `symfish derive` and in provenance (default: the name).",
    "model.base": "Floating base: `planar` (x, y, ψ) or `6dof` (x, y, z, ψ, θ, φ; Z-Y-X Euler angles).",
    "water": "The fluid and the hydrodynamic coefficients (SPEC §9).",
    "water.density_kg_m3": "Water density ρ (kg/m³).",
    "water.gravity_m_s2": "Gravitational acceleration g (m/s²).",
    "water.added_mass_coefficient": "Cm: multiple of Lighthill's added mass ¼πρs² per unit length.",
    "water.drag_coefficient": "Cd: cross-flow drag coefficient on the section's projected extent.",
    "water.friction_coefficient": "Skin friction: Cf itself (`quadratic`) or the multiple of Blasius' "
    "flat-plate value (`laminar`).",
    "water.source": "Where the coefficients come from (free text, copied into provenance).",
    "water.trailing_edge_scale": "Multiple of Lighthill's large-amplitude trailing-edge force.",
    "water.friction_law": "`quadratic` (constant Cf, force ∝ U²) or `laminar` (Blasius, Cf ∝ Re^−½).",
    "water.kinematic_viscosity_m2_s": "Kinematic viscosity ν of the water (m²/s), for the Reynolds number.",
    "water.terms": "Optional hydrodynamic terms switched on, by name "
    "(`symfish.water.catalogue.OPTIONAL`); each adds the coefficient key named with it in this table.",
    "water.form_drag_coefficient": "`head_form_drag` term: axial pressure drag coefficient on the head's frontal area.",
    "water.boundary_layer_thinning": "`boundary_layer_thinning` term: weight of the normal speed in the "
    "skin-friction slip speed.",
    "water.swept_area_drag_coefficient": "`swept_area_drag` term: pressure drag coefficient on the frontal "
    "area a section sweeps, the axial drag growing with the undulation.",
    "water.trailing_edge_stall_ratio": "`trailing_edge_stall` term: tip lateral/forward speed ratio at "
    "which the trailing-edge force is halved.",
    "water.fin_separation_fraction": "`fin_separation` term: fraction of the caudal fin's leading-edge "
    "suction (the axial part of Lighthill's trailing-edge force) lost to separated flow, 0–1.",
    "servos": "One table per servo type, `[servos.NAME]`; joints name it.",
    "servos.NAME.stall_torque_N_m": "Stall torque at `voltage_V` (N·m).",
    "servos.NAME.no_load_speed_rad_s": "No-load speed at `voltage_V` (rad/s).",
    "servos.NAME.voltage_V": "Supply voltage the two figures above are quoted at (V).",
    "servos.NAME.mass_kg": "The servo's mass (kg), for the record (links carry the mass).",
    "servos.NAME.torque_limit_fraction": "Flat torque limit as a fraction of the stall torque, used by "
    "the servo check and exported as URDF `effort`.",
    "links": "`[[links]]`, nose to tail, one more than joints; link i lives in DH frame i.",
    "links[].name": "Unique link name.",
    "links[].mass_kg": "Mass (kg).",
    "links[].com_m": "Centre of mass in the link's frame (m).",
    "links[].inertia_kg_m2": "Inertia about the COM, `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` (kg·m²), positive "
    "definite and satisfying the triangle inequality.",
    "links[].length_m": "Length along the link's axis (m); the body length is their sum.",
    "links[].centre_m": "Geometric centre in the link's frame (m): where the water acts.",
    "links[].span_m": "Extent of the section along the frame's z axis (m): the depth, for added mass and drag.",
    "links[].volume_m3": "Displaced volume (m³): buoyancy ρgV.",
    "links[].width_m": "Extent of the section along the frame's y axis (m); default `span_m` (a round section).",
    "links[].buoyancy_centre_m": "Centre of buoyancy in the link's frame (m); default `centre_m`.",
    "links[].wetted_length_m": "Length of the axis that meets the water (m), centred on `centre_m`; default "
    "`length_m`. A short plate on a longer hinge spacing, or a fin behind a gap; the last link's wetted part "
    "must end at the tail tip (the trailing edge).",
    "joints": "`[[joints]]`: joint i connects link i to link i + 1; its DH row places frame i.",
    "joints[].name": "Unique joint name.",
    "joints[].servo": "Name of the `[servos.NAME]` table that drives it.",
    "joints[].theta_offset_rad": "DH θ offset (rad): `T = Rz(θ0 + q) · Tz(d) · Tx(a) · Rx(α)`.",
    "joints[].d_m": "DH offset d along the previous z (m).",
    "joints[].a_m": "DH length a along the new x (m); negative: the link extends backwards.",
    "joints[].alpha_rad": "DH twist α about the new x (rad).",
    "joints[].angle_min_rad": "Lower joint-angle limit (rad).",
    "joints[].angle_max_rad": "Upper joint-angle limit (rad).",
    "joints[].calibration": "Angle → pulse map of the joint's servo: pulse = neutral + direction · us_per_rad · angle.",
    "joints[].calibration.neutral_us": "Pulse at angle 0 (µs), strictly between `min_us` and `max_us`.",
    "joints[].calibration.us_per_rad": "Pulse change per radian (µs/rad).",
    "joints[].calibration.direction": "+1 or −1: the servo's sense of rotation.",
    "joints[].calibration.min_us": "Smallest pulse ever exported or sent (µs).",
    "joints[].calibration.max_us": "Largest pulse ever exported or sent (µs).",
    "joints[].calibration.deadband_us": "The servo's dead band (µs).",
    "markers": "Optional: which tracked markers the fish's recordings hold (`symfish.model.markers`).",
    "markers.positions_m": "Each marker's distance behind marker 0 along the straight body (m), in "
    "column order, non-decreasing, 2 to 64 of them.",
    "markers.tolerance_m": "How far a recording's median marker distances may be off (m, RMS).",
    "provenance": "Written by `symfish identify`: the recordings' SHA-256, the fit, its covariance and "
    "band; kept as is (see the calibration page).",
}


@dataclass
class Field:
    """One field as the reader reads it: ``kind`` and the ranges / defaults / choices seen."""

    path: str
    kind: str
    allowed: list = field(default_factory=list)
    default: str = ""
    required: bool = True


def _normal(path: str, servo_names: set[str]) -> str:
    path = re.sub(r"\[\d+\]", "[]", path)
    for name in servo_names:
        path = path.replace(f"servos.{name}.", "servos.NAME.")
    return path


def _range(lo, hi, strict_lo: bool = False) -> str:
    if lo is None and hi is None:
        return "any finite"
    return f"{'(' if strict_lo else '['}{'-∞' if lo is None else f'{lo:g}'}, {'∞' if hi is None else f'{hi:g}'}]"


@contextmanager
def _recording(fields: dict[str, Field], servo_names: set[str], accepted: list[str], label: str):
    from symfish.model.validate import Reader

    saved = {
        name: getattr(Reader, name)
        for name in ("number", "integer", "vector", "string", "table", "tables", "unknown_keys")
    }

    def note(path: str, key: str, kind: str, allowed: str = "", default: str = ""):
        full = _normal(f"{path}.{key}" if path else key, servo_names)
        entry = fields.setdefault(full, Field(full, kind))
        if entry.kind == "?":
            entry.kind = kind
        if allowed and (label, allowed) not in entry.allowed:
            entry.allowed.append((label, allowed))
        if default:
            entry.default = default

    def number(self, data, key, path, *, lo=None, hi=None, strict_lo=False, default=None):
        note(path, key, "number", _range(lo, hi, strict_lo), "" if default is None else f"{default:g}")
        return saved["number"](self, data, key, path, lo=lo, hi=hi, strict_lo=strict_lo, default=default)

    def integer(self, data, key, path, *, lo, hi):
        note(path, key, "integer", f"[{lo}, {hi}]")
        return saved["integer"](self, data, key, path, lo=lo, hi=hi)

    def vector(self, data, key, path, size, bound=None):
        limit = f"each in [{bound.lo:g}, {bound.hi:g}] {bound.unit}" if bound else "finite"
        size_text = "2–64 numbers" if key == "positions_m" else f"{size} numbers"
        note(path, key, "list", f"{size_text}, {limit}")
        return saved["vector"](self, data, key, path, size, bound)

    def string(self, data, key, path, choices=None, default=None):
        note(
            path,
            key,
            "string",
            " / ".join(f"`{c}`" for c in choices) if choices else "non-empty",
            "" if default is None else f"`{default}`",
        )
        return saved["string"](self, data, key, path, choices, default)

    def table(self, data, key, path, required=True):
        note(path, key, "table")
        return saved["table"](self, data, key, path, required)

    def tables(self, data, key, path, max_count):
        note(path, key, "array of tables", f"1–{max_count}")
        return saved["tables"](self, data, key, path, max_count)

    def unknown_keys(self, data, allowed, path):
        for key in sorted(allowed):
            full = _normal(f"{path}.{key}" if path else key, servo_names)
            if full not in accepted:
                accepted.append(full)
        return saved["unknown_keys"](self, data, allowed, path)

    try:
        for name, fn in (
            ("number", number),
            ("integer", integer),
            ("vector", vector),
            ("string", string),
            ("table", table),
            ("tables", tables),
            ("unknown_keys", unknown_keys),
        ):
            setattr(Reader, name, fn)
        yield
    finally:
        for name, fn in saved.items():
            setattr(Reader, name, fn)


def _full_models() -> list[dict]:
    """The paper fish with every optional field given, under each friction law."""
    from symfish.model import bundled_model_path
    from symfish.water.catalogue import OPTIONAL

    data = tomllib.loads(bundled_model_path("paper_fish").read_text(encoding="utf-8"))
    data["links"][0]["width_m"] = 0.05
    data["links"][0]["buoyancy_centre_m"] = [0.075, 0.0, 0.005]
    data["links"][0]["wetted_length_m"] = data["links"][0]["length_m"]
    data["markers"] = {"positions_m": [0.0, 0.15, 0.3], "tolerance_m": 0.05}
    data["provenance"] = {}
    water = data["water"]
    water.update(trailing_edge_scale=1.0, kinematic_viscosity_m2_s=1.0e-6, terms=list(OPTIONAL))
    for specs in OPTIONAL.values():
        for spec in specs:
            water[spec.key] = spec.default
    laminar = copy.deepcopy(data)
    laminar["water"]["friction_law"] = "laminar"
    laminar["water"]["friction_coefficient"] = 1.0
    return [data, laminar]


def _delete(data: dict, path: str) -> dict:
    """A copy of ``data`` without the field ``path`` (in every array entry and servo)."""
    data = copy.deepcopy(data)
    parts = path.split(".")

    def drop(node, rest):
        head, *tail = rest
        key = head.removesuffix("[]")
        items = node.values() if head == "NAME" else [node.get(key)] if key in node else []
        if not tail and head != "NAME":
            node.pop(key, None)
            return
        for item in items:
            for child in item if isinstance(item, list) else [item]:
                if isinstance(child, dict):
                    drop(child, tail)

    drop(data, parts)
    return data


def _is_required(data: dict, path: str, servo_names: set[str]) -> bool:
    """True when the reader reports the field itself once it is left out."""
    from symfish.infra.errors import ModelError
    from symfish.model import parse_model

    try:
        parse_model(_delete(data, path), "full-model.toml")
    except ModelError as exc:
        return any(_normal(p.field, servo_names) == path for p in exc.problems)
    return False


def reader_fields() -> dict[str, Field]:
    """Every field :func:`symfish.model.parse_model` reads, in the order it reads them."""
    from symfish.model import parse_model

    fields: dict[str, Field] = {}
    accepted: list[str] = []
    models = _full_models()
    names = set(models[0]["servos"])
    for data in models:
        with _recording(fields, names, accepted, data["water"].get("friction_law", "quadratic")):
            parse_model(data, "full-model.toml")
    kinds = {"provenance": "table", "markers": "table", "water.terms": "list of names"}
    for path in accepted:  # read without an accessor (checked by hand in symfish.model)
        if path not in fields:
            items = list(fields.items())
            children = [i for i, (p, _) in enumerate(items) if p.startswith(path + ".")]
            parent = max((p for p in fields if path.startswith(p + ".")), key=len, default=None)
            after = [i for i, (p, _) in enumerate(items) if parent and p.startswith(parent)]
            at = children[0] if children else (after[-1] + 1 if after else len(items))
            items.insert(at, (path, Field(path, kinds.get(path, "?"))))
            fields = dict(items)
    for f in fields.values():
        f.required = _is_required(models[0], f.path, names)
        texts = list(dict.fromkeys(a for _, a in f.allowed))
        f.allowed = texts if len(texts) <= 1 else [f"{law}: {a}" for law, a in f.allowed]
    if fields.get("model.description") and fields["model.description"].default == f"`{models[0]['model']['name']}`":
        fields["model.description"].default = "the name"
    return fields


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def field_table() -> tuple[list[str], list[str], list[str]]:
    """The table's Markdown lines, the fields without a meaning, and the meanings without a field."""
    fields = reader_fields()
    tops = [p for p in fields if "." not in p]
    rank = {p: i for i, p in enumerate(fields)}

    def key(path: str) -> tuple:
        top = path.split(".")[0]
        return (tops.index(top) if top in tops else len(tops), "." in path, not fields[path].required, rank[path])

    lines = ["| field | type | allowed | default | meaning |", "|---|---|---|---|---|"]
    for path in sorted(fields, key=key):
        f = fields[path]
        default = f.default or ("required" if f.required else "optional")
        cells = [f"`{f.path}`", f.kind, "; ".join(f.allowed) or "—", default, MEANING.get(f.path, "")]
        lines.append("| " + " | ".join(_cell(c) or "—" for c in cells) + " |")
    return lines, [p for p in fields if p not in MEANING], [p for p in MEANING if p not in fields]


class ModelFieldsDirective(SphinxDirective):
    """``symfish-model-fields``: the reader's field table (see the module docstring)."""

    def run(self) -> list[nodes.Node]:
        lines, undocumented, stale = field_table()
        for path in undocumented:
            LOG.warning(
                "model field %r is read by symfish.model but has no meaning in docs/_ext/model_fields.py",
                path,
                location=self.get_location(),
            )
        for path in stale:
            LOG.warning(
                "docs/_ext/model_fields.py describes %r, which symfish.model does not read",
                path,
                location=self.get_location(),
            )
        node = nodes.container()
        self.state.nested_parse(StringList(lines, source="<symfish-model-fields>"), self.content_offset, node)
        return node.children
