"""Independent reference implementations for tests and benchmarks (optional extras).

:func:`pinocchio_chain` builds a fish model's rigid chain (no water) in
Pinocchio (PyPI ``pin``): root joints PX, PY, RZ (planar) or PX, PY, PZ, RZ,
RY, RX (the Z-Y-X Euler base), then one revolute RZ joint per DH row. Joint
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

from symfish.errors import MissingBackendError
from symfish.model import FishModel, Joint, Link

__all__ = ["pinocchio_chain", "dh_fixed_part", "link_inertia_matrix", "rot_x", "rot_z", "VARIANTS"]

VARIANTS = ("dh", "inertia_at_joint", "offset_dropped", "craig")


def rot_z(a: float) -> np.ndarray:
    """Rotation matrix about z (rad)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(a: float) -> np.ndarray:
    """Rotation matrix about x (rad)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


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


def pinocchio_chain(model: FishModel, variant: str = "dh") -> Any:
    """The model's rigid chain as a ``pinocchio.Model`` (gravity along −z world)."""
    pin = _pin()
    se3 = lambda R, p: pin.SE3(np.asarray(R, dtype=float), np.asarray(p, dtype=float))  # noqa: E731
    inertia = lambda link: pin.Inertia(link.mass_kg, np.array(link.com_m), link_inertia_matrix(link))  # noqa: E731
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, 0.0, -model.water.gravity_m_s2])
    roots = ([pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()] if model.base == "planar"
             else [pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
                   pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()])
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
