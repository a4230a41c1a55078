"""URDF import: dynamics equal Pinocchio's on the same URDF; export → import round trips.

The hand-written ``tests/data/urdf/arm_not_dh.urdf`` has joint origins that
are not in DH form (arbitrary xyz/rpy), axes along −z and skewed, fixed
joints between links and a massless fixed side branch. symfish's base
coordinates are those of DH frame 0, which the importer reports
(``base_frame``, in the root link); Pinocchio gets the same robot with its
root joint on a massless link fixed at that frame (a ``fixed`` joint with the
inverse transform to the original root), so both use the same coordinates and
Pinocchio's own URDF parser does all the rest (fixed-joint merging, rpy,
unaligned axes). Agreement ≤ 1e-12 relative, at random states.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from symfish.infra.errors import ModelError
from symfish.interop.dh_fit import dh_frames, fit_dh
from symfish.interop.frames import nums, rpy_of
from symfish.interop.urdf import urdf_text
from symfish.interop.urdf_import import import_urdf, write_imported
from symfish.model import load_model
from symfish.reference.pinocchio import pinocchio_from_urdf
from tests.helpers.derive import chain_model, compiled, evaluate
from tests.helpers.interop import random_states, relative, symfish_terms

pin = pytest.importorskip("pinocchio")

ARM = Path(__file__).parent.parent / "data" / "urdf" / "arm_not_dh.urdf"
RTOL = 1e-12


def _rooted_at_frame0(urdf: str, imported) -> str:
    """The same URDF with a massless root link at DH frame 0 (fixed to the original root)."""
    root = ET.fromstring(urdf)
    inverse = imported.base_frame.inverse()
    root.insert(0, ET.fromstring('<link name="symfish_frame0"/>'))
    root.insert(
        1,
        ET.fromstring(
            f'<joint name="symfish_frame0_fixed" type="fixed"><parent link="symfish_frame0"/>'
            f'<child link="{imported.root_link}"/>'
            f'<origin xyz="{nums(inverse.p)}" rpy="{nums(rpy_of(inverse.R))}"/></joint>'
        ),
    )
    return ET.tostring(root, encoding="unicode")


def worst_against_pinocchio(urdf: str, imported, seed: int, n: int = 30) -> dict[str, float]:
    model = imported.model
    pm = pinocchio_from_urdf(_rooted_at_frame0(urdf, imported), model.base, model.water.gravity_m_s2)
    data = pm.createData()
    assert pm.nv == model.n_q
    worst = dict.fromkeys(("D", "bias", "tau"), 0.0)
    for q, dq, ddq in random_states(model, n, seed):
        D = pin.crba(pm, data, q).copy()
        ref = {
            "D": np.triu(D) + np.triu(D, 1).T,
            "bias": pin.nonLinearEffects(pm, data, q, dq).copy(),
            "tau": pin.rnea(pm, data, q, dq, ddq).copy(),
        }
        for key, ours in zip(ref, symfish_terms(model, q, dq, ddq), strict=True):
            worst[key] = max(worst[key], relative(ours, ref[key]))
    return worst


@pytest.mark.parametrize("base", ["planar", "6dof"])
def test_non_dh_urdf_imports_to_pinocchio_dynamics(base: str) -> None:
    imported = import_urdf(ARM, base)
    assert imported.model.n_joints == 3 and len(imported.model.links) == 4
    assert not np.allclose(imported.base_frame.p, 0.0)  # the test needs a real base offset
    worst = worst_against_pinocchio(ARM.read_text(), imported, seed=11)
    print(f"imported arm_not_dh ({base}) vs Pinocchio on the URDF: {worst}")
    assert max(worst.values()) <= RTOL, worst


def test_a_wrong_base_frame_is_detected() -> None:
    """The comparison can fail: Pinocchio rooted at the URDF root instead of frame 0 disagrees."""
    imported = import_urdf(ARM, "6dof")
    pm = pinocchio_from_urdf(ARM.read_text(), "6dof", 9.81)
    q, dq, ddq = next(random_states(imported.model, 1, 0))
    tau = pin.rnea(pm, pm.createData(), q, dq, ddq)
    assert relative(symfish_terms(imported.model, q, dq, ddq)[2], tau) > 1e-3


def test_imported_file_loads_and_marks_assumptions(tmp_path) -> None:
    imported = import_urdf(ARM, "planar")
    path = write_imported(imported, tmp_path / "arm.toml")
    model = load_model(path)
    assert [j.name for j in model.joints] == ["j1", "j2", "j3"]
    assert [link.name for link in model.links] == ["base", "upper", "fore", "tip"]
    text = path.read_text()
    assert text.count("# ASSUMPTION") >= 10
    assert "span_m = 0.0  # ASSUMPTION" in text
    assert "merged across fixed joints: base, camera, plate" in text
    assert "the pose of DH frame 0, which sits in root link 'base'" in text
    assert any("planar base: the swimming plane" in a for a in imported.assumptions)
    assert model.links[0].mass_kg == pytest.approx(0.7, rel=1e-15)  # base + plate (+ massless camera)
    tip = model.links[3]
    assert (tip.length_m, tip.span_m) == pytest.approx((0.1, 0.08), rel=1e-12)  # from its box
    assert model.joints[0].angle_min_rad == -1.2 and model.joints[0].servo.stall_torque_N_m == 1.6
    assert import_urdf(ARM, "planar").text == imported.text  # deterministic


@pytest.mark.parametrize(("n", "base", "spatial"), [(3, "planar", False), (3, "planar", True), (3, "6dof", True)])
def test_export_import_round_trip_gives_identical_dynamics(n: int, base: str, spatial: bool, tmp_path) -> None:
    original = chain_model(n, base, seed=80 + n, spatial_dh=spatial)
    (tmp_path / "c.urdf").write_text(urdf_text(original))
    back = import_urdf(tmp_path / "c.urdf", base)
    assert np.allclose(back.base_frame.R, np.eye(3)) and np.allclose(back.base_frame.p, 0.0, atol=1e-15)
    for row_a, row_b in zip(original.joints[:-1], back.model.joints[:-1], strict=True):  # last row: a = d = 0
        got = (row_b.theta_offset_rad, row_b.d_m, row_b.a_m, row_b.alpha_rad)
        want = (row_a.theta_offset_rad, row_a.d_m, row_a.a_m, row_a.alpha_rad)
        assert got == pytest.approx(want, abs=1e-12) or not spatial  # general rows: same or equivalent
    worst = 0.0
    for water in (False, True):
        a, b = compiled(original, water), compiled(back.model, water)
        for q, dq, ddq in random_states(original, 20, n):
            worst = max(
                worst,
                relative(evaluate(b.mass_matrix, q), evaluate(a.mass_matrix, q)),
                relative(evaluate(b.inverse_dynamics, q, dq, ddq), evaluate(a.inverse_dynamics, q, dq, ddq)),
            )
    print(f"round trip {base} n={n} spatial={spatial}: worst relative difference {worst:.3g}")
    assert worst <= RTOL


def test_bundled_fish_round_trip_keeps_rows_and_link_geometry(tmp_path) -> None:
    fish = load_model("fish_4link")
    (tmp_path / "f.urdf").write_text(urdf_text(fish))
    back = import_urdf(tmp_path / "f.urdf").model
    assert [(j.a_m, j.theta_offset_rad) for j in back.joints[:-1]] == [(j.a_m, 0.0) for j in fish.joints[:-1]]
    for a, b in zip(fish.links, back.links, strict=True):
        assert (b.length_m, b.span_m, b.volume_m3) == pytest.approx((a.length_m, a.span_m, a.volume_m3), rel=1e-14)


def test_dh_fit_reproduces_the_axes() -> None:
    """Fitted frames put every z axis on its joint axis (a property, random skew axes)."""
    rng = np.random.default_rng(3)
    points = [rng.normal(size=3) * 0.1 for _ in range(5)]
    axes = [v / np.linalg.norm(v) for v in rng.normal(size=(5, 3))]
    frame0, rows = fit_dh(points, axes)
    for frame, p, u in zip(dh_frames(frame0, rows), points, axes, strict=False):
        z = frame.R[:, 2]
        assert np.allclose(z, u, atol=1e-12)
        assert np.linalg.norm(np.cross(frame.p - p, u)) <= 1e-12  # origin on the axis


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    text = ARM.read_text()
    assert old in text
    path = tmp_path / "bad.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ('name="j2" type="revolute"', 'name="j2" type="continuous"', ["j2", "continuous"]),
        ('name="j3" type="revolute"', 'name="j3" type="prismatic"', ["j3", "prismatic"]),
        (
            '<link name="tip">',
            '<joint name="extra" type="revolute"><parent link="fore"/><child link="tip2"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            '<link name="tip2"><inertial><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5"/>'
            '</inertial></link><link name="tip">',
            ["not a serial chain", "fore", "extra", "j3"],
        ),
        ('lower="-1.2" upper="1.0"', 'lower="0.2" upper="1.0"', ["j1", "0.2", "lower <= 0 <= upper"]),
        ('<mass value="0.3"/>', '<mass value="0.0"/>', ["upper", "mass > 0"]),
        ('<child link="fore"/>', '<child link="forearm"/>', ["j2", "forearm", "must name a <link>"]),
    ],
)
def test_unsupported_urdfs_are_clear_model_errors(tmp_path, old: str, new: str, words: list[str]) -> None:
    path = _edited(tmp_path, old, new)
    with pytest.raises(ModelError) as err:
        import_urdf(path)
    message = str(err.value)
    assert str(path) in message
    for word in words:
        assert word in message, message


def test_unreadable_and_wrong_files(tmp_path) -> None:
    with pytest.raises(ModelError, match="cannot read URDF"):
        import_urdf(tmp_path / "missing.urdf")
    (tmp_path / "x.urdf").write_text("<robot><link name='a'>")
    with pytest.raises(ModelError, match="not well-formed"):
        import_urdf(tmp_path / "x.urdf")
    (tmp_path / "y.urdf").write_text("<robot name='r'><link name='a'/></robot>")
    with pytest.raises(ModelError, match="revolute joints"):
        import_urdf(tmp_path / "y.urdf")


def test_limits_beyond_half_a_turn_are_clipped_and_said(tmp_path) -> None:
    path = _edited(tmp_path, 'lower="-0.9" upper="0.9"', 'lower="-4.0" upper="0.9"')
    imported = import_urdf(path)
    assert imported.model.joints[1].angle_min_rad == -math.pi
    assert any("clipped" in a for a in imported.assumptions)
