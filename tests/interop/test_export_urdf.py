"""URDF export against Pinocchio's URDF parser and adam-robotics (water off).

Pinocchio reads the exported text under the root joint matching the model's
base (:func:`symfish.reference.pinocchio_root`); its CRBA mass matrix,
``nonLinearEffects`` and RNEA must equal symfish's water-off ``mass_matrix``,
``bias`` and ``inverse_dynamics`` to ≤ 1e-12 (relative to the largest entry)
at random states, for random chains with general DH rows (θ0, d, α ≠ 0) and
full inertia tensors, and for the bundled fish.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from symfish.interop.urdf import urdf_text, write_urdf
from symfish.model import load_model
from symfish.reference.pinocchio import pinocchio_chain_by_hand, pinocchio_from_urdf
from tests.helpers.derive import chain_model
from tests.helpers.interop import random_states, relative, symfish_terms

pin = pytest.importorskip("pinocchio")

RTOL = 1e-12
N_STATES = 30


def worst_against_pinocchio(model, seed: int) -> dict[str, float]:
    pm = pinocchio_from_urdf(urdf_text(model), model.base, model.water.gravity_m_s2)
    data = pm.createData()
    assert (pm.nq, pm.nv) == (model.n_q, model.n_q)
    worst = dict.fromkeys(("D", "bias", "tau"), 0.0)
    for q, dq, ddq in random_states(model, N_STATES, seed):
        D = pin.crba(pm, data, q).copy()
        D = np.triu(D) + np.triu(D, 1).T
        ref = {
            "D": D,
            "bias": pin.nonLinearEffects(pm, data, q, dq).copy(),
            "tau": pin.rnea(pm, data, q, dq, ddq).copy(),
        }
        for key, ours in zip(ref, symfish_terms(model, q, dq, ddq), strict=True):
            worst[key] = max(worst[key], relative(ours, ref[key]))
    return worst


@pytest.mark.parametrize(("n", "base"), [(1, "planar"), (3, "planar"), (2, "6dof"), (3, "6dof")])
def test_random_chain_urdf_matches_pinocchio(n: int, base: str) -> None:
    worst = worst_against_pinocchio(chain_model(n, base, seed=50 + n), seed=n)
    print(f"URDF vs Pinocchio, {base} n={n}: {worst}")
    assert max(worst.values()) <= RTOL, worst


@pytest.mark.parametrize("name", ["paper_fish", "fish_4link"])
def test_bundled_fish_urdf_matches_pinocchio(name: str) -> None:
    worst = worst_against_pinocchio(load_model(name), seed=3)
    print(f"URDF vs Pinocchio, {name}: {worst}")
    assert max(worst.values()) <= RTOL, worst


def test_urdf_route_equals_the_hand_built_chain() -> None:
    """Pinocchio from the URDF and Pinocchio built joint by joint give the same D."""
    model = chain_model(3, "6dof", seed=61)
    a = pinocchio_from_urdf(urdf_text(model), model.base, model.water.gravity_m_s2)
    b = pinocchio_chain_by_hand(model)
    q = np.random.default_rng(0).uniform(-1, 1, model.n_q)
    Da, Db = pin.crba(a, a.createData(), q), pin.crba(b, b.createData(), q)
    assert relative(np.triu(Da), np.triu(Db)) <= RTOL


def test_a_wrong_inertia_frame_is_detected() -> None:
    """The comparison can fail: inertias written in the joint frame (α ignored) disagree."""
    model = chain_model(2, "planar", seed=62)
    text = urdf_text(model)
    root = ET.fromstring(text)
    for origin in root.iter("origin"):
        origin.set("rpy", "0 0 0")  # drop every rotation: joints and inertial frames
    pm = pinocchio_from_urdf(ET.tostring(root, encoding="unicode"), model.base, 9.81)
    q, dq, ddq = next(random_states(model, 1, 0))
    tau = pin.rnea(pm, pm.createData(), q, dq, ddq)
    assert relative(symfish_terms(model, q, dq, ddq)[2], tau) > 1e-3


def test_urdf_fields_limits_and_boxes() -> None:
    model = load_model("paper_fish_3d")  # sections with width_m != span_m
    root = ET.fromstring(urdf_text(model))
    links = root.findall("link")
    assert [link.get("name") for link in links] == [link.name for link in model.links]
    for joint, el in zip(model.joints, root.findall("joint"), strict=True):
        limit = el.find("limit")
        assert el.get("type") == "revolute"
        assert float(limit.get("lower")) == joint.angle_min_rad
        assert float(limit.get("upper")) == joint.angle_max_rad
        assert float(limit.get("effort")) == pytest.approx(0.5 * 1.108, rel=1e-15)
        assert float(limit.get("velocity")) == joint.servo.no_load_speed_rad_s
    for link, el in zip(model.links, links, strict=True):  # both extents of the section
        size = [float(v) for v in el.find("visual/geometry/box").get("size").split()]
        assert size == [link.length_m, link.width_m, link.span_m]
        assert el.find("collision/geometry/box").get("size") == el.find("visual/geometry/box").get("size")


def test_urdf_bytes_are_deterministic_and_written_atomically(tmp_path) -> None:
    model = chain_model(3, "planar", seed=63)
    out = write_urdf(model, tmp_path / "sub" / "fish.urdf")
    assert out.read_bytes() == urdf_text(model).encode() == urdf_text(chain_model(3, "planar", 63)).encode()
    assert [p.name for p in out.parent.iterdir()] == ["fish.urdf"]  # no temporary file left


def test_adam_loads_the_urdf_and_agrees_with_symfish(tmp_path) -> None:
    """adam-robotics (CasADi) on the exported URDF: its free-flyer M restricted to the planar rows."""
    pytest.importorskip("adam.casadi")
    import casadi as ca
    from adam.casadi import KinDynComputations

    model = load_model("fish_4link")
    path = write_urdf(model, tmp_path / "fish.urdf")
    kd = KinDynComputations(
        str(path), [j.name for j in model.joints], gravity=np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0])
    )
    rows = [0, 1, 5] + list(range(6, 6 + model.n_joints))  # x, y, yaw of the free flyer, joints
    worst = 0.0
    for q, _, _ in random_states(model, 10, 4):
        c, s = np.cos(q[2]), np.sin(q[2])
        H = np.array([[c, -s, 0, q[0]], [s, c, 0, q[1]], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        M = np.array(ca.DM(kd.mass_matrix_fun()(H, q[3:])))
        worst = max(worst, relative(M[np.ix_(rows, rows)], symfish_terms(model, q, q, q)[0]))
    print(f"adam mass matrix vs symfish (fish_4link, 10 states): {worst:.3g}")
    assert worst <= RTOL
