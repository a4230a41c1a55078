"""The Pinocchio reference (optional extra ``pin``): a fish model's rigid chain built independently.

:func:`pinocchio_chain` is a fish model's rigid chain (no water) in Pinocchio
(PyPI ``pin``): Pinocchio's own URDF parser reads symfish's URDF export
(:func:`symfish.interop.urdf.urdf_text`) under the matching root joint
(:func:`pinocchio_root`): a composite PX, PY, RZ (planar) or PX, PY, PZ, RZ,
RY, RX (the Z-Y-X Euler base), so Pinocchio's coordinates are symfish's.

:func:`pinocchio_chain_by_hand` builds the same chain joint by joint with
Pinocchio's API (the cross-check of the URDF route, and of the deliberately
wrong variants below): one revolute RZ joint per DH row. Joint
``i`` sits in joint ``i-1``'s frame at ``F_{i-1} · Rz(θ0_i)``, where ``F =
Tz(d) Tx(a) Rx(α)`` is the fixed part of a DH row (identity before joint 1);
link ``i``'s inertia, given in DH frame ``i`` (after the whole row), hangs off
joint ``i`` through ``F_i`` (SPEC §1 pitfalls). Pinocchio's CRBA fills only
the upper triangle of D: symmetrise before comparing.

``variant`` builds deliberately wrong mappings, to show that a comparison
detects them: ``"inertia_at_joint"`` (inertia attached before the row's fixed
part), ``"offset_dropped"`` (θ0 ignored), ``"craig"`` (joint ``i`` placed after
row ``i``'s own fixed part: the modified convention with the same numbers).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from symfish.infra.errors import MissingBackendError
from symfish.interop.frames import rot_x, rot_z
from symfish.interop.urdf import urdf_text
from symfish.model.fish import FishModel, Joint, Link

__all__ = [
    "pinocchio_chain",
    "pinocchio_chain_by_hand",
    "pinocchio_root",
    "pinocchio_from_urdf",
    "dh_fixed_part",
    "link_inertia_matrix",
    "rot_x",
    "rot_z",
    "VARIANTS",
]

VARIANTS = ("dh", "inertia_at_joint", "offset_dropped", "craig")


def dh_fixed_part(joint: Joint) -> tuple[np.ndarray, np.ndarray]:
    """``Tz(d) Tx(a) Rx(α)`` of a DH row as (rotation, translation in m)."""
    return rot_x(joint.alpha_rad), np.array([joint.a_m, 0.0, joint.d_m])


def link_inertia_matrix(link: Link) -> np.ndarray:
    """The 3×3 inertia about the COM (kg·m²) from the model's six components."""
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _pin() -> Any:
    try:
        import pinocchio
    except ImportError:
        raise MissingBackendError("Pinocchio is not installed: pip install 'symfish[test]' (PyPI pin)") from None
    return pinocchio


def pinocchio_root(base: str) -> Any:
    """The root joint whose coordinates are symfish's base coordinates (planar or 6dof)."""
    pin = _pin()
    root = pin.JointModelComposite()
    names = ("PX", "PY", "RZ") if base == "planar" else ("PX", "PY", "PZ", "RZ", "RY", "RX")
    for name in names:
        root.addJoint(getattr(pin, f"JointModel{name}")())
    return root


def pinocchio_from_urdf(urdf: str, base: str, gravity_m_s2: float) -> Any:
    """A ``pinocchio.Model`` from URDF text under :func:`pinocchio_root` (gravity −g along z)."""
    pin = _pin()
    pm = pin.buildModelFromXML(urdf, pinocchio_root(base))
    pm.gravity.linear = np.array([0.0, 0.0, -gravity_m_s2])
    return pm


def pinocchio_chain(model: FishModel, variant: str = "dh") -> Any:
    """The model's rigid chain as a ``pinocchio.Model`` (gravity along −z world).

    ``variant="dh"``: Pinocchio's URDF parser on symfish's URDF export; any
    other variant: :func:`pinocchio_chain_by_hand`.
    """
    if variant != "dh":
        return pinocchio_chain_by_hand(model, variant)

    return pinocchio_from_urdf(urdf_text(model), model.base, model.water.gravity_m_s2)


def pinocchio_chain_by_hand(model: FishModel, variant: str = "dh") -> Any:
    """The chain built joint by joint with Pinocchio's API (see the module docstring)."""
    pin = _pin()
    se3 = lambda R, p: pin.SE3(np.asarray(R, dtype=float), np.asarray(p, dtype=float))  # noqa: E731
    inertia = lambda link: pin.Inertia(link.mass_kg, np.array(link.com_m), link_inertia_matrix(link))  # noqa: E731
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, 0.0, -model.water.gravity_m_s2])
    roots = (
        [pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()]
        if model.base == "planar"
        else [
            pin.JointModelPX(),
            pin.JointModelPY(),
            pin.JointModelPZ(),
            pin.JointModelRZ(),
            pin.JointModelRY(),
            pin.JointModelRX(),
        ]
    )
    parent = 0
    for k, jm in enumerate(roots):
        parent = pm.addJoint(parent, jm, pin.SE3.Identity(), f"root{k}")
    pm.appendBodyToJoint(parent, inertia(model.links[0]), pin.SE3.Identity())
    previous_fixed = pin.SE3.Identity()
    for i, joint in enumerate(model.joints):
        offset = 0.0 if variant == "offset_dropped" else joint.theta_offset_rad
        fixed = se3(*dh_fixed_part(joint))
        if variant == "craig":
            placement, body = fixed * se3(rot_z(offset), np.zeros(3)), pin.SE3.Identity()
        else:
            placement = previous_fixed * se3(rot_z(offset), np.zeros(3))
            body = pin.SE3.Identity() if variant == "inertia_at_joint" else fixed
        parent = pm.addJoint(parent, pin.JointModelRZ(), placement, joint.name)
        pm.appendBodyToJoint(parent, inertia(model.links[i + 1]), body)
        previous_fixed = fixed
    return pm
