"""A URDF serial chain of revolute joints, read at q = 0 into the root link's frame.

Parsed with :mod:`xml.etree.ElementTree`. Links joined by ``fixed`` joints
are merged into one rigid body (masses added, the inertia moved to the
common COM by the parallel-axis theorem), so a fixed joint anywhere in the
chain, or a fixed side branch (a sensor frame), is fine. The moving joints
must be ``revolute`` and form one serial chain from the root: a body with two
moving child joints, a link with two parents, several roots, a joint naming a
missing link, or a ``continuous``, ``prismatic``, ``planar`` or ``floating``
joint is a :class:`~symfish.infra.errors.ModelError` naming the file, the joint or
link, and the value.

Everything is expressed in the root link's frame at q = 0 (SI units, as URDF).
"""

from __future__ import annotations

import io
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from symfish.infra.errors import BadValue, ModelError
from symfish.infra.guard import read_input
from symfish.interop.frames import Pose, rpy_matrix
from symfish.model.bounds import ANGLE_RAD, EFFORT_N_M, INERTIA_KG_M2, LENGTH_M, MASS_KG, POSITION_M, SPEED_RAD_S, Bound
from symfish.model.fish import MAX_JOINTS

__all__ = ["UrdfBody", "UrdfJoint", "UrdfChain", "read_urdf_chain", "MAX_ELEMENTS"]

#: Most <link> plus <joint> elements a URDF may hold: a 12-joint chain with fixed side frames
#: (sensors, fins) needs a few dozen.
MAX_ELEMENTS = 2000
#: An axis is a direction (normalised on reading); a component beyond this is a typo.
_AXIS = Bound(-1.0e6, 1.0e6, "1", "an axis is a direction, normalised on reading")
_LIMIT = Bound(-1.0e6, 1.0e6, "rad", "a limit beyond ±π is clipped to ±π; beyond 1e6 it is a typo")


@dataclass
class UrdfBody:
    """A rigid body: its links, mass (kg), COM (m) and inertia about the COM (kg·m²), root frame."""

    name: str
    links: list[str]
    mass_kg: float = 0.0
    com_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia_kg_m2: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    box: tuple[Pose, np.ndarray] | None = None  # (box frame in the root frame, edge lengths m)


@dataclass(frozen=True)
class UrdfJoint:
    """A revolute joint at q = 0: a point on its axis and the unit axis (root frame), limits."""

    name: str
    point_m: np.ndarray
    axis: np.ndarray
    lower_rad: float
    upper_rad: float
    effort_N_m: float
    velocity_rad_s: float


@dataclass(frozen=True)
class UrdfChain:
    """The robot: name, root link, bodies (n + 1, root first) and revolute joints (n)."""

    name: str
    root_link: str
    bodies: list[UrdfBody]
    joints: list[UrdfJoint]
    file: str


def _fail(file: str, field_: str, value, allowed: str) -> ModelError:
    return ModelError(f"cannot import URDF {file}", [BadValue(field_, value, allowed, file)])


def _vector(file: str, el: ET.Element | None, key: str, default: str, where: str, bound: Bound) -> np.ndarray:
    text = default if el is None else el.get(key, default)
    try:
        v = np.array([float(x) for x in text.split()], dtype=float)
    except ValueError:
        v = np.array([])
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise _fail(file, f"{where}.{key}", text, "three finite numbers")
    if not all(bound.holds(float(x)) for x in v):
        raise _fail(file, f"{where}.{key}", text, f"three numbers, each {bound.text()}")
    return v


def _origin(file: str, el: ET.Element, where: str) -> Pose:
    o = el.find("origin")
    return Pose(
        rpy_matrix(_vector(file, o, "rpy", "0 0 0", f"{where}.origin", ANGLE_RAD)),
        _vector(file, o, "xyz", "0 0 0", f"{where}.origin", POSITION_M),
    )


def _number(
    file: str, el: ET.Element | None, key: str, where: str, bound: Bound, default: float | None = None
) -> float:
    text = None if el is None else el.get(key)
    if text is None:
        if default is not None:
            return default
        raise _fail(file, f"{where}.{key}", None, "required number is missing")
    try:
        value = float(text)
    except ValueError:
        raise _fail(file, f"{where}.{key}", text, "must be a number") from None
    if not math.isfinite(value):
        raise _fail(file, f"{where}.{key}", text, "must be finite")
    if not bound.holds(value):
        raise _fail(file, f"{where}.{key}", text, f"must be {bound.text()}")
    return value


def _add_inertial(file: str, body: UrdfBody, link: ET.Element, pose: Pose) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    where = f"link {link.get('name')!r}.inertial"
    m = _number(file, inertial.find("mass"), "value", f"{where}.mass", MASS_KG)
    el = inertial.find("inertia")
    ixx, ixy, ixz, iyy, iyz, izz = (
        _number(file, el, k, f"{where}.inertia", INERTIA_KG_M2, 0.0) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    )
    frame = pose @ _origin(file, inertial, where)
    I = frame.R @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ frame.R.T
    total = body.mass_kg + m
    if body.mass_kg == 0:  # the first mass: taken as it is (no rounding through a weighted mean)
        body.mass_kg, body.com_m, body.inertia_kg_m2 = m, frame.p, I
        return
    com = (body.mass_kg * body.com_m + m * frame.p) / total
    body.inertia_kg_m2 = _shifted(body.inertia_kg_m2, body.mass_kg, body.com_m - com) + _shifted(I, m, frame.p - com)
    body.mass_kg, body.com_m = total, com


def _shifted(I: np.ndarray, m: float, r: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: an inertia about a COM moved to a point ``r`` away (kg·m²)."""
    return I + m * (float(r @ r) * np.eye(3) - np.outer(r, r))


def _box(file: str, link: ET.Element, pose: Pose) -> tuple[Pose, np.ndarray] | None:
    for tag in ("visual", "collision"):
        for shape in link.findall(tag):
            box = shape.find("geometry/box")
            if box is not None:
                where = f"link {link.get('name')!r}.{tag}.geometry.box"
                return pose @ _origin(file, shape, f"link {link.get('name')!r}.{tag}"), _vector(
                    file, box, "size", "", where, LENGTH_M
                )
    return None


def _read(path: Path) -> ET.Element:
    raw = read_input(path, "URDF", ModelError)  # refused by its size before any parsing
    try:
        root = ET.parse(io.BytesIO(raw)).getroot()
    except ET.ParseError as exc:
        raise ModelError(f"URDF {path} is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise _fail(str(path), "root element", root.tag, "a URDF file's root element is <robot>")
    count = len(root.findall("link")) + len(root.findall("joint"))
    if count > MAX_ELEMENTS:
        raise _fail(str(path), "<link> and <joint> elements", count, f"at most {MAX_ELEMENTS}")
    return root


def read_urdf_chain(path: str | Path) -> UrdfChain:
    """Read a URDF serial chain of revolute joints (see the module docstring)."""
    path = Path(path)
    file = str(path)
    root = _read(path)
    links = {el.get("name"): el for el in root.findall("link")}
    children: dict[str, list[ET.Element]] = {name: [] for name in links}
    parent_of: dict[str, str] = {}
    for j in root.findall("joint"):
        name, kind = j.get("name"), j.get("type")
        parent, child = (j.find(t).get("link") if j.find(t) is not None else None for t in ("parent", "child"))
        for role, link in (("parent", parent), ("child", child)):
            if link not in links:
                raise _fail(file, f"joint {name!r}.{role}", link, "must name a <link> of the file")
        if kind not in ("revolute", "fixed"):
            raise _fail(
                file,
                f"joint {name!r}.type",
                kind,
                "symfish imports revolute joints (and fixed ones, merged); "
                "continuous, prismatic, planar and floating joints are not supported",
            )
        if child in parent_of:
            raise _fail(
                file,
                f"link {child!r}",
                f"child of joints {parent_of[child]!r} and {name!r}",
                "not a tree: a link has one parent joint",
            )
        parent_of[child] = name
        children[parent].append(j)
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1:
        raise _fail(file, "root links", roots, "exactly one link that is no joint's child")
    return _walk(file, root.get("name", path.stem), roots[0], links, children)


def _walk(file: str, robot: str, root_name: str, links: dict, children: dict) -> UrdfChain:
    bodies: list[UrdfBody] = []
    joints: list[UrdfJoint] = []
    start: tuple[str, Pose] | None = (root_name, Pose.identity())
    while start is not None:
        body = UrdfBody(start[0], [])
        moving: list[tuple[ET.Element, Pose]] = []
        stack = [start]
        while stack:  # the links reachable through fixed joints
            name, pose = stack.pop()
            body.links.append(name)
            _add_inertial(file, body, links[name], pose)
            if body.box is None and name == body.name:
                body.box = _box(file, links[name], pose)
            for j in children[name]:
                child_pose = pose @ _origin(file, j, f"joint {j.get('name')!r}")
                if j.get("type") == "fixed":
                    stack.append((j.find("child").get("link"), child_pose))
                else:
                    moving.append((j, child_pose))
        bodies.append(body)
        if len(moving) > 1:
            names = [j.get("name") for j, _ in moving]
            raise _fail(
                file,
                f"link {body.name!r}",
                f"moving child joints {names}",
                "not a serial chain: each body may have one moving child joint",
            )
        start = None
        if moving:
            j, pose = moving[0]
            joints.append(_joint(file, j, pose))
            start = (j.find("child").get("link"), pose)
    reached = {name for body in bodies for name in body.links}
    if len(reached) != len(links):
        raise _fail(file, "links", sorted(set(links) - reached), f"not connected to the root link {root_name!r}")
    if not joints or len(joints) > MAX_JOINTS:
        raise _fail(file, "revolute joints", len(joints), f"between 1 and {MAX_JOINTS}")
    return UrdfChain(robot, root_name, bodies, joints, file)


def _joint(file: str, j: ET.Element, pose: Pose) -> UrdfJoint:
    where = f"joint {j.get('name')!r}"
    axis = _vector(file, j.find("axis"), "xyz", "1 0 0", f"{where}.axis", _AXIS)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        raise _fail(file, f"{where}.axis.xyz", axis.tolist(), "a nonzero direction")
    limit = j.find("limit")
    if limit is None:
        raise _fail(file, f"{where}.limit", None, "a revolute joint needs <limit lower upper effort velocity>")
    return UrdfJoint(
        j.get("name"),
        pose.p,
        pose.R @ (axis / norm),
        _number(file, limit, "lower", f"{where}.limit", _LIMIT, 0.0),
        _number(file, limit, "upper", f"{where}.limit", _LIMIT, 0.0),
        _number(file, limit, "effort", f"{where}.limit", EFFORT_N_M, 0.0),
        _number(file, limit, "velocity", f"{where}.limit", SPEED_RAD_S, 0.0),
    )
