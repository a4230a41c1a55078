"""Reading a fish model file: a TOML file checked whole into a :class:`~symfish.model.fish.FishModel`.

The file names each unit in its keys (``mass_kg``, ``a_m``, ``stall_torque_N_m``);
the units and frames are :mod:`symfish.model.fish`'s. :func:`load_model` checks the
whole file and raises one :class:`~symfish.infra.errors.ModelError` listing every
problem (file, field path, value, what is allowed).
"""

from __future__ import annotations

import hashlib
import math
from importlib import resources
from pathlib import Path

from symfish.derive.options import BASES
from symfish.infra.errors import ModelError
from symfish.model.bounds import INERTIA_KG_M2, POSITION_M
from symfish.model.fish import MAX_JOINTS, Calibration, FishModel, Joint, Link, Servo, Water
from symfish.model.markers import parse_markers
from symfish.model.validate import Reader, read_toml
from symfish.water.catalogue import FRICTION_LAWS, OPTIONAL, term_specs

__all__ = ["load_model", "parse_model", "bundled_models", "bundled_model_path"]


def bundled_models() -> list[str]:
    """Names of the model files shipped in :mod:`symfish.models`."""
    folder = resources.files("symfish.models")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def bundled_model_path(name: str) -> Path:
    """Path of a bundled model by name (``"paper_fish"``) or file name."""
    stem = name[:-5] if name.endswith(".toml") else name
    path = Path(str(resources.files("symfish.models").joinpath(stem + ".toml")))
    if not path.is_file():
        raise ModelError(f"no bundled model {name!r}; bundled: {', '.join(bundled_models())}")
    return path


def load_model(source: str | Path) -> FishModel:
    """Read and validate a model file (a path, or the name of a bundled model)."""
    path = Path(source)
    if not path.is_file() and not str(source).endswith(".toml") and "/" not in str(source):
        path = bundled_model_path(str(source))
    data, raw = read_toml(path, ModelError, "model")
    return parse_model(data, str(path), hashlib.sha256(raw).hexdigest())


def parse_model(data: dict, file: str | None = None, sha256: str = "") -> FishModel:
    """Validate a parsed model table; raise one ModelError listing every problem."""
    r = Reader(file)
    r.unknown_keys(data, {"model", "water", "servos", "links", "joints", "provenance", "markers"}, "")
    if not isinstance(data.get("provenance", {}), dict):  # written by `symfish identify`, kept as is
        r.fail("provenance", data.get("provenance"), "must be a table")
    head = r.table(data, "model", "")
    r.unknown_keys(head, {"name", "description", "base"}, "model")
    name = r.string(head, "name", "model")
    description = r.string(head, "description", "model", default=name)
    base = r.string(head, "base", "model", choices=BASES, default="planar")
    water = _water(r, r.table(data, "water", ""))
    servos = _servos(r, r.table(data, "servos", ""))
    links = [_link(r, t, f"links[{i}]") for i, t in enumerate(r.tables(data, "links", "", MAX_JOINTS + 1))]
    joint_tables = r.tables(data, "joints", "", MAX_JOINTS)
    joints = [_joint(r, t, f"joints[{i}]", servos) for i, t in enumerate(joint_tables)]
    if links and joint_tables and len(links) != len(joint_tables) + 1:
        r.fail("links", f"{len(links)} links, {len(joint_tables)} joints", "need exactly one more link than joints")
    _unique(r, "links", [link.name for link in links])
    _wetted_at_tip(r, links)
    _unique(r, "joints", [j.name for j in joints])
    markers = parse_markers(r, data["markers"]) if "markers" in data else None
    r.raise_if_any(ModelError, f"invalid model file {file or '<table>'}")
    return FishModel(name, description, base, water, tuple(links), tuple(joints), file, sha256, markers)


def _water(r: Reader, t: dict) -> Water:
    keys = {
        "density_kg_m3",
        "gravity_m_s2",
        "added_mass_coefficient",
        "drag_coefficient",
        "friction_coefficient",
        "source",
        "trailing_edge_scale",
        "friction_law",
        "kinematic_viscosity_m2_s",
        "terms",
    }
    terms = _terms(r, t)
    optional = term_specs(terms)
    r.unknown_keys(t, keys | {s.key for s in optional}, "water")
    law = r.string(t, "friction_law", "water", choices=FRICTION_LAWS, default="quadratic")
    extra = {s.key: r.number(t, s.key, "water", lo=s.lo, hi=s.hi) for s in optional if s.key in t}
    return Water(
        density_kg_m3=r.number(t, "density_kg_m3", "water", lo=0.0, hi=2000.0),
        gravity_m_s2=r.number(t, "gravity_m_s2", "water", lo=0.0, hi=30.0),
        added_mass_coefficient=r.number(t, "added_mass_coefficient", "water", lo=0.0, hi=5.0),
        drag_coefficient=r.number(t, "drag_coefficient", "water", lo=0.0, hi=10.0),
        # quadratic: Cf itself; laminar: the multiple of Blasius' flat-plate value
        friction_coefficient=r.number(
            t, "friction_coefficient", "water", lo=0.0, hi=1.0 if law == "quadratic" else 100.0
        ),
        source=r.string(t, "source", "water", default="unspecified"),
        trailing_edge_scale=r.number(t, "trailing_edge_scale", "water", lo=0.0, hi=10.0, default=1.0),
        friction_law=law or "quadratic",
        kinematic_viscosity_m2_s=r.number(t, "kinematic_viscosity_m2_s", "water", lo=1e-8, hi=1e-3, default=1.0e-6),
        terms=terms,
        extra=tuple(sorted(extra.items())),
    )


def _terms(r: Reader, t: dict) -> tuple[str, ...]:
    """``[water] terms``: a list of distinct optional term names (default none)."""
    names = t.get("terms", [])
    allowed = ", ".join(OPTIONAL) or "none defined"
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        r.fail("water.terms", names, f"a list of term names among: {allowed}")
        return ()
    bad = [n for n in names if n not in OPTIONAL]
    if bad or len(set(names)) != len(names):
        r.fail("water.terms", names, f"distinct term names among: {allowed}")
        return tuple(n for n in dict.fromkeys(names) if n in OPTIONAL)
    return tuple(names)


def _servos(r: Reader, t: dict) -> dict[str, Servo]:
    servos = {}
    keys = {"stall_torque_N_m", "no_load_speed_rad_s", "voltage_V", "mass_kg", "torque_limit_fraction"}
    for sname, st in t.items():
        path = f"servos.{sname}"
        if not isinstance(st, dict):
            r.fail(path, st, "must be a table")
            continue
        r.unknown_keys(st, keys, path)
        servos[sname] = Servo(
            name=sname,
            stall_torque_N_m=r.number(st, "stall_torque_N_m", path, lo=0.0, hi=100.0, strict_lo=True),
            no_load_speed_rad_s=r.number(st, "no_load_speed_rad_s", path, lo=0.0, hi=100.0, strict_lo=True),
            voltage_V=r.number(st, "voltage_V", path, lo=0.0, hi=48.0, strict_lo=True),
            mass_kg=r.number(st, "mass_kg", path, lo=0.0, hi=10.0),
            torque_limit_fraction=r.number(st, "torque_limit_fraction", path, lo=0.0, hi=1.0, strict_lo=True),
        )
    return servos


def _link(r: Reader, t: dict, path: str) -> Link:
    keys = {
        "name",
        "mass_kg",
        "com_m",
        "inertia_kg_m2",
        "length_m",
        "centre_m",
        "span_m",
        "volume_m3",
        "width_m",
        "buoyancy_centre_m",
        "wetted_length_m",
    }
    r.unknown_keys(t, keys, path)
    mass = r.number(t, "mass_kg", path, lo=0.0, hi=1000.0, strict_lo=True)
    before = len(r.problems)
    inertia = r.vector(t, "inertia_kg_m2", path, 6, INERTIA_KG_M2)
    if len(r.problems) == before:  # a malformed vector is reported once, not again as indefinite
        _check_inertia(r, inertia, f"{path}.inertia_kg_m2")
    link = Link(
        name=r.string(t, "name", path),
        mass_kg=mass,
        com_m=r.vector(t, "com_m", path, 3, POSITION_M),  # type: ignore[arg-type]
        inertia_kg_m2=inertia,  # type: ignore[arg-type]
        length_m=r.number(t, "length_m", path, lo=0.0, hi=100.0, strict_lo=True),
        centre_m=r.vector(t, "centre_m", path, 3, POSITION_M),  # type: ignore[arg-type]
        span_m=r.number(t, "span_m", path, lo=0.0, hi=100.0),
        volume_m3=r.number(t, "volume_m3", path, lo=0.0, hi=1000.0),
        width_m=r.number(t, "width_m", path, lo=0.0, hi=100.0) if "width_m" in t else None,
        buoyancy_centre_m=(
            r.vector(t, "buoyancy_centre_m", path, 3, POSITION_M)  # type: ignore[arg-type]
            if "buoyancy_centre_m" in t
            else None
        ),
        wetted_length_m=(
            r.number(t, "wetted_length_m", path, lo=0.0, hi=100.0, strict_lo=True) if "wetted_length_m" in t else None
        ),
    )
    if not r.reported(f"{path}.length_m", f"{path}.centre_m", f"{path}.wetted_length_m"):
        _check_wetted(r, link, path)  # a value the reader refused is reported once, not again here
    return link


WETTED_TOL_M = 1e-9  #: how far (m) a wetted extent may pass its link's ends (rounding of the file's decimals)


def _check_wetted(r: Reader, link: Link, path: str) -> None:
    """The wetted part ``centre ± wetted/2`` lies on the link, between its rear end (x = 0) and its front
    (x = ``length_m``)."""
    if link.wetted_length_m is None:
        return
    cx, half = link.centre_m[0], link.wetted_length_m / 2.0
    if cx - half < -WETTED_TOL_M or cx + half > link.length_m + WETTED_TOL_M:
        r.fail(
            f"{path}.wetted_length_m",
            link.wetted_length_m,
            f"centre_m[0] ± wetted_length_m/2 = [{cx - half:g}, {cx + half:g}] m must lie on the link, "
            f"within [0, length_m = {link.length_m:g}] m",
        )


def _wetted_at_tip(r: Reader, links: list[Link]) -> None:
    """The last link's wetted part reaches the tail tip (its frame origin), where the trailing edge acts."""
    if not links or links[-1].wetted_length_m is None:
        return
    last, path = links[-1], f"links[{len(links) - 1}]"
    if r.reported(f"{path}.length_m", f"{path}.centre_m", f"{path}.wetted_length_m"):
        return  # its wetted part is already reported (or a value it needs)
    rear = last.centre_m[0] - last.wetted_length_m / 2.0
    if abs(rear) > WETTED_TOL_M:
        r.fail(
            f"{path}.wetted_length_m",
            last.wetted_length_m,
            f"the last link's wetted part must end at the tail tip: centre_m[0] − wetted_length_m/2 = {rear:g} m, "
            "not 0 (the trailing-edge force acts at the tip)",
        )


def _check_inertia(r: Reader, inertia: tuple[float, ...], field: str) -> None:
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    # Products, not ``**``: float ``**`` raises OverflowError on huge values, ``*`` gives inf.
    minors = (
        ixx,
        ixx * iyy - ixy * ixy,
        ixx * (iyy * izz - iyz * iyz) - ixy * (ixy * izz - iyz * ixz) + ixz * (ixy * iyz - iyy * ixz),
    )
    triangle = ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy
    if not all(math.isfinite(m) and m > 0 for m in minors) or not triangle:
        r.fail(field, list(inertia), "must be positive definite and satisfy the triangle inequality")


def _joint(r: Reader, t: dict, path: str, servos: dict[str, Servo]) -> Joint:
    keys = {
        "name",
        "servo",
        "theta_offset_rad",
        "d_m",
        "a_m",
        "alpha_rad",
        "angle_min_rad",
        "angle_max_rad",
        "calibration",
    }
    r.unknown_keys(t, keys, path)
    servo_name = r.string(t, "servo", path)
    servo = servos.get(servo_name)
    if servo is None and servo_name != "?":
        r.fail(f"{path}.servo", servo_name, "must name a [servos.NAME] table: " + ", ".join(servos))
    lo = r.number(t, "angle_min_rad", path, lo=-math.pi, hi=0.0)
    hi = r.number(t, "angle_max_rad", path, lo=0.0, hi=math.pi)
    return Joint(
        name=r.string(t, "name", path),
        servo=servo or Servo("?", 1.0, 1.0, 1.0, 0.0, 1.0),
        theta_offset_rad=r.number(t, "theta_offset_rad", path, lo=-2 * math.pi, hi=2 * math.pi),
        d_m=r.number(t, "d_m", path, lo=-100.0, hi=100.0),
        a_m=r.number(t, "a_m", path, lo=-100.0, hi=100.0),
        alpha_rad=r.number(t, "alpha_rad", path, lo=-2 * math.pi, hi=2 * math.pi),
        angle_min_rad=lo,
        angle_max_rad=hi,
        calibration=_calibration(r, r.table(t, "calibration", path), f"{path}.calibration"),
    )


def _calibration(r: Reader, t: dict, path: str) -> Calibration:
    r.unknown_keys(t, {"neutral_us", "us_per_rad", "direction", "min_us", "max_us", "deadband_us"}, path)
    direction = r.integer(t, "direction", path, lo=-1, hi=1)
    if direction == 0:
        r.fail(f"{path}.direction", 0, "must be 1 or -1")
    min_us = r.integer(t, "min_us", path, lo=400, hi=2600)
    max_us = r.integer(t, "max_us", path, lo=400, hi=2600)
    neutral = r.number(t, "neutral_us", path, lo=400.0, hi=2600.0)
    if not min_us < neutral < max_us:
        r.fail(f"{path}.neutral_us", neutral, f"must lie strictly between min_us={min_us} and max_us={max_us}")
    return Calibration(
        neutral_us=neutral,
        us_per_rad=r.number(t, "us_per_rad", path, lo=0.0, hi=10000.0, strict_lo=True),
        direction=direction or 1,
        min_us=min_us,
        max_us=max_us,
        deadband_us=r.number(t, "deadband_us", path, lo=0.0, hi=100.0),
    )


def _unique(r: Reader, field: str, names: list[str]) -> None:
    seen: set[str] = set()
    for i, n in enumerate(names):
        if n in seen:
            r.fail(f"{field}[{i}].name", n, "names must be unique")
        seen.add(n)
