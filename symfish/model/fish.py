"""The fish model's data: links, DH joints, servos, water and markers.

:func:`~symfish.model.read.load_model` returns a :class:`FishModel`.

All quantities are SI (m, kg, s, rad, N·m).

Frames follow standard Denavit–Hartenberg (SPEC §1):
``T(i-1, i) = Rz(theta_offset_i + q_i) · Tz(d_i) · Tx(a_i) · Rx(alpha_i)``.
Frame 0 is the head, rigidly attached to the floating base; link ``i`` (0-based
in :attr:`FishModel.links`) lives in frame ``i``; its COM, inertia and
geometric centre are expressed in that frame, after the whole DH row.

This module holds the data only; it imports no other symfish module, so every
stage can name these types without loading the file readers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Water", "Servo", "Calibration", "Link", "Joint", "FishModel", "MarkerLayout", "MAX_JOINTS", "MAX_MARKERS"]

MAX_JOINTS = 12
MAX_MARKERS = 64  #: most markers a layout may list


@dataclass(frozen=True)
class MarkerLayout:
    """The tracked markers a recording of this fish holds (``[markers]`` of the model file).

    ``positions_m``: each marker's distance behind marker 0 along the straight
    body (m), in the recording's column order; ``tolerance_m``: how far a
    recording's median marker-0 distance may be from it (tracking noise,
    markers off the midline, a bent body).
    """

    positions_m: tuple[float, ...]
    tolerance_m: float

    @property
    def count(self) -> int:
        """Number of markers."""
        return len(self.positions_m)


@dataclass(frozen=True)
class Water:
    """Fluid properties and hydrodynamic coefficients (SI, dimensionless)."""

    density_kg_m3: float
    gravity_m_s2: float
    added_mass_coefficient: float
    drag_coefficient: float
    friction_coefficient: float
    source: str
    trailing_edge_scale: float = 1.0
    #: skin-friction law (:data:`symfish.water.skin_friction.FRICTION_LAWS`): "quadratic" (constant Cf,
    #: force ∝ U²), "laminar" (Blasius, Cf ∝ Re^−½, force ∝ U^1.5; friction_coefficient scales it),
    #: "ittc57" or "transition" (a body's C_F(Re) with its form factor; :mod:`symfish.water.friction_laws`)
    friction_law: str = "quadratic"
    kinematic_viscosity_m2_s: float = 1.0e-6  #: ν of the water (fresh water at 20 °C), for Re
    #: optional hydrodynamic terms the file names (:data:`symfish.water.catalogue.OPTIONAL`), in order
    terms: tuple[str, ...] = ()
    #: their coefficients' values as ``([water] key, value)`` pairs, sorted by key (absent: the term's default)
    extra: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Servo:
    """A DC-motor hobby servo: stall torque (N·m) and no-load speed (rad/s)."""

    name: str
    stall_torque_N_m: float
    no_load_speed_rad_s: float
    voltage_V: float
    mass_kg: float
    torque_limit_fraction: float


@dataclass(frozen=True)
class Calibration:
    """Angle → pulse map: pulse = neutral + direction · us_per_rad · angle (µs)."""

    neutral_us: float
    us_per_rad: float
    direction: int
    min_us: int
    max_us: int
    deadband_us: float


@dataclass(frozen=True)
class Link:
    """A rigid link in its own DH frame: mass (kg), COM (m), inertia about the COM (kg·m²).

    The section: ``span_m`` is its extent along the link frame's z axis (the
    depth, for a yaw chain whose frames keep z up) and ``width_m`` its extent
    along the frame's y axis (default ``span_m``: a round section). Added mass
    and normal drag for motion along y use the extent along z, and vice versa.
    Buoyancy ``ρ g V`` acts at ``buoyancy_centre_m`` (frame i; default
    ``centre_m``, the centre of the part in the water); a link whose mass and ``ρV`` agree to
    rounding is neutrally buoyant, its net weight exactly 0 (:func:`symfish.derive.params.net_weight`).
    The water loads act on ``wetted_length_m`` of the axis centred on ``centre_m`` (default the
    whole ``length_m``): a link that is a short plate on a longer hinge spacing (a segmented tail)
    or a fin behind a gap meets the water only there; the last link's wetted part ends at the tail
    tip, where the trailing-edge force acts.
    """

    name: str
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kg_m2: tuple[float, float, float, float, float, float]
    length_m: float
    centre_m: tuple[float, float, float]
    span_m: float
    volume_m3: float
    width_m: float | None = None
    buoyancy_centre_m: tuple[float, float, float] | None = None
    wetted_length_m: float | None = None

    @property
    def wetted_m(self) -> float:
        """Length (m) of the link's axis that meets the water, centred on ``centre_m``."""
        return self.length_m if self.wetted_length_m is None else self.wetted_length_m

    @property
    def body_centre_m(self) -> tuple[float, float, float]:
        """Centre (m, frame i) of the link's own extent ``x ∈ [0, length_m]``, where drawings and exported
        boxes put it: ``centre_m``, unless a wetted length puts the water on part of the link, then
        ``(length_m/2, centre_m[1], centre_m[2])``."""
        if self.wetted_length_m is None:
            return self.centre_m
        return (self.length_m / 2.0, self.centre_m[1], self.centre_m[2])

    @property
    def section_m(self) -> tuple[float, float]:
        """Extents of the section along the link frame's y and z axes (m)."""
        return (self.span_m if self.width_m is None else self.width_m, self.span_m)

    @property
    def buoyancy_centre(self) -> tuple[float, float, float]:
        """Centre of buoyancy in the link frame (m); the geometric centre unless the file gives one."""
        return self.centre_m if self.buoyancy_centre_m is None else self.buoyancy_centre_m


@dataclass(frozen=True)
class Joint:
    """A revolute joint: its DH row (m, rad), angle limits (rad), servo and calibration."""

    name: str
    servo: Servo
    theta_offset_rad: float
    d_m: float
    a_m: float
    alpha_rad: float
    angle_min_rad: float
    angle_max_rad: float
    calibration: Calibration


@dataclass(frozen=True)
class FishModel:
    """A validated fish: ``len(links) == len(joints) + 1``; base "planar" or "6dof"."""

    name: str
    description: str
    base: str
    water: Water
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    path: str | None
    sha256: str
    markers: MarkerLayout | None = None  #: the marker layout of its recordings, if the file gives one

    @property
    def n_joints(self) -> int:
        """Number of actuated joints n."""
        return len(self.joints)

    @property
    def n_base(self) -> int:
        """Base coordinates: 3 (x, y, yaw) planar, 6 (x, y, z, yaw, pitch, roll) 6-DOF."""
        return 3 if self.base == "planar" else 6

    @property
    def n_q(self) -> int:
        """Generalised coordinates: base + joints."""
        return self.n_base + self.n_joints

    @property
    def body_length_m(self) -> float:
        """Nose-to-tail length: the sum of the link lengths (m)."""
        return sum(link.length_m for link in self.links)

    @property
    def total_mass_kg(self) -> float:
        """Sum of the link masses (kg)."""
        return sum(link.mass_kg for link in self.links)

    def joint_kinds(self) -> tuple[tuple[str, int], ...]:
        """Each joint's axis in the straight body (q = 0), seen in the head frame.

        ``("yaw", s)`` for an axis along ``s·z₀`` (bends the body sideways),
        ``("pitch", s)`` for an axis along ``s·y₀`` (bends it up or down),
        ``("other", 0)`` otherwise (to within 1e-6). A positive angle of a
        yaw joint with ``s = +1`` turns the links behind it counter-clockwise
        seen from above; of a pitch joint with ``s = +1``, nose-down (the
        links behind it, which extend backwards, swing up).
        """
        R = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        kinds = []
        for j in self.joints:
            axis = [R[0][2], R[1][2], R[2][2]]  # joint i turns about z of frame i-1
            if abs(abs(axis[2]) - 1.0) < 1e-6:
                kinds.append(("yaw", 1 if axis[2] > 0 else -1))
            elif abs(abs(axis[1]) - 1.0) < 1e-6:
                kinds.append(("pitch", 1 if axis[1] > 0 else -1))
            else:
                kinds.append(("other", 0))
            ct, st = math.cos(j.theta_offset_rad), math.sin(j.theta_offset_rad)
            ca_, sa = math.cos(j.alpha_rad), math.sin(j.alpha_rad)
            step = [[ct, -st * ca_, st * sa], [st, ct * ca_, -ct * sa], [0.0, sa, ca_]]
            R = [[sum(R[r][k] * step[k][c] for k in range(3)) for c in range(3)] for r in range(3)]
        return tuple(kinds)
