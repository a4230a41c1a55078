"""Export → import gives the model file back, for every bundled model on both bases.

URDF: ``urdf_text`` → file → ``import_urdf`` (its symfish extension carries
what URDF cannot). The imported model's water, servos, calibrations, base,
description and link sections equal the original's exactly; DH rows, COMs and
inertias (moved through the URDF's frames) to 1e-12; symfish's compiled D(q),
bias h + c and hydrostatics c(q) of the two models agree to ≤ 1e-12 relative,
water off and on, at q = 0 and random states.

MJCF (no MJCF importer exists): ``mjcf_text`` loads in MuJoCo, every
``<custom>`` field MuJoCo holds decodes to the model's value exactly, and
MuJoCo's mass matrix and bias (planar) / hydrostatics at rest (6-DOF: weight,
``Jᵀ qfrc_bias`` at dq = 0) equal symfish's water-off terms to ≤ 1e-12. Water
on has no MuJoCo equivalent (its fluid model is not Lighthill's): only the
custom fields and ``<option density viscosity>`` carry it.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from symfish.interop.extension import flat_fields, model_tables
from symfish.interop.frames import quat_of, rot_x, rot_y, rot_z
from symfish.interop.mjcf import mjcf_text
from symfish.interop.urdf import urdf_text
from symfish.interop.urdf_import import import_urdf
from symfish.model import FishModel, bundled_models, load_model
from tests.helpers.derive import compiled, evaluate
from tests.helpers.interop import random_states

ROOT = Path(__file__).parent.parent.parent
MODELS = bundled_models() + sorted(str(p.relative_to(ROOT)) for p in (ROOT / "ocp" / "models").glob("*.toml"))
RTOL = 1e-12
N_STATES = 6


def _model(name: str, base: str) -> FishModel:
    path = ROOT / name if name.endswith(".toml") else name
    return dataclasses.replace(load_model(path), base=base)


class Worst:
    """Per term: the largest difference over the states relative to the term's largest entry over them,
    and for the generalised forces at least a thousandth of the fish's weight × length (N·m): c of a
    planar base is zero by symmetry, its entries are round-off, not a scale."""

    def __init__(self, model: FishModel) -> None:
        self.diff: dict[str, float] = {}
        self.scale: dict[str, float] = {}
        self.floor = 1e-3 * model.total_mass_kg * model.water.gravity_m_s2 * model.body_length_m

    def add(self, key: str, ours, ref) -> None:
        ours, ref = np.asarray(ours, dtype=float).ravel(), np.asarray(ref, dtype=float).ravel()
        self.diff[key] = max(self.diff.get(key, 0.0), float(np.max(np.abs(ours - ref))))
        floor = 0.0 if key.startswith("D") else self.floor
        self.scale[key] = max(self.scale.get(key, floor), float(np.max(np.abs(ref))))

    def relative(self) -> dict[str, float]:
        return {k: d / self.scale[k] if self.scale[k] > 0 else d for k, d in self.diff.items()}


def _states(model: FishModel):
    yield np.zeros(model.n_q), np.zeros(model.n_q)
    for q, dq, _ in random_states(model, N_STATES, seed=7):
        yield q, dq


def dynamics_difference(a: FishModel, b: FishModel) -> dict[str, float]:
    """Worst relative difference of D, bias and hydrostatics c, water off and on."""
    worst = Worst(a)
    for water in (False, True):
        fa, fb = compiled(a, water), compiled(b, water)
        for q, dq in _states(a):
            for key, f, args in (("D", "mass_matrix", (q,)), ("bias", "bias", (q, dq)), ("c", "gravity", (q,))):
                worst.add(
                    f"{key} water {'on' if water else 'off'}",
                    evaluate(getattr(fb, f), *args),
                    evaluate(getattr(fa, f), *args),
                )
    return worst.relative()


def _round_trip(model: FishModel, tmp_path: Path) -> FishModel:
    path = tmp_path / "fish.urdf"
    path.write_text(urdf_text(model))
    imported = import_urdf(path)
    assert imported.assumptions == (), imported.assumptions
    return imported.model


def _assert_same_file(a: FishModel, b: FishModel) -> None:
    whole = [f.name for f in dataclasses.fields(a) if f.name not in ("links", "joints", "path", "sha256")]
    assert [getattr(b, k) for k in whole] == [getattr(a, k) for k in whole]  # water, base, markers, …
    for ja, jb in zip(a.joints, b.joints, strict=True):
        assert (jb.name, jb.servo, jb.calibration, jb.angle_min_rad, jb.angle_max_rad) == (
            ja.name,
            ja.servo,
            ja.calibration,
            ja.angle_min_rad,
            ja.angle_max_rad,
        )
        row = ("theta_offset_rad", "d_m", "a_m", "alpha_rad")
        assert [getattr(jb, k) for k in row] == [getattr(ja, k) for k in row]
    for la, lb in zip(a.links, b.links, strict=True):
        exact = (
            "name",
            "mass_kg",
            "length_m",
            "centre_m",
            "span_m",
            "width_m",
            "volume_m3",
            "buoyancy_centre_m",
            "wetted_length_m",
        )
        assert [getattr(lb, k) for k in exact] == [getattr(la, k) for k in exact]
        np.testing.assert_allclose(lb.com_m, la.com_m, rtol=0, atol=1e-15)
        np.testing.assert_allclose(lb.inertia_kg_m2, la.inertia_kg_m2, rtol=0, atol=1e-15 * max(la.inertia_kg_m2))


@pytest.mark.parametrize("base", ["planar", "6dof"])
@pytest.mark.parametrize("name", MODELS)
def test_urdf_round_trip_gives_the_model_back(name: str, base: str, tmp_path) -> None:
    model = _model(name, base)
    back = _round_trip(model, tmp_path)
    _assert_same_file(model, back)
    worst = dynamics_difference(model, back)
    print(f"URDF round trip {name} ({base}): " + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))
    assert max(worst.values()) <= RTOL, worst


def test_the_comparison_sees_a_dropped_width_and_buoyancy_centre(tmp_path) -> None:
    """Without the extension's link data (the old export), D and c differ: the test can fail."""
    model = load_model("paper_fish_3d")
    stripped = dataclasses.replace(
        model, links=tuple(dataclasses.replace(link, width_m=None, buoyancy_centre_m=None) for link in model.links)
    )
    worst = dynamics_difference(model, stripped)
    assert worst["D water on"] > 0.1 and worst["c water on"] > 0.1, worst


def test_a_urdf_without_the_extension_lists_what_it_assumed(tmp_path) -> None:
    text = urdf_text(load_model("paper_fish_3d"))
    lines = [line for line in text.splitlines() if "symfish:" not in line or "xmlns" in line]
    (tmp_path / "plain.urdf").write_text("\n".join(lines))
    imported = import_urdf(tmp_path / "plain.urdf", "6dof")
    notes = "\n".join(imported.assumptions)
    for link in imported.model.links:
        assert f"link {link.name!r}: volume_m3 = the box's volume; buoyancy_centre_m = the box's centre" in notes
    assert "water: density_kg_m3" in notes and "calibration = placeholder" in notes
    head = imported.model.links[0]
    assert (head.length_m, head.width_m, head.span_m) == (0.15, 0.05, 0.08)  # both extents from the box


def test_an_edited_urdf_falls_back_to_fitted_rows_and_says_so(tmp_path) -> None:
    text = urdf_text(load_model("fish_4link"))
    first = '<origin xyz="-0.1'
    assert first in text
    (tmp_path / "edited.urdf").write_text(text.replace(first, '<origin xyz="-0.12', 1))
    imported = import_urdf(tmp_path / "edited.urdf")
    assert any("do not reproduce" in note for note in imported.assumptions), imported.assumptions
    assert imported.model.water == load_model("fish_4link").water  # the rest of the extension still applies


def test_other_urdf_readers_load_the_extended_file(tmp_path) -> None:
    pin = pytest.importorskip("pinocchio")
    mujoco = pytest.importorskip("mujoco")
    model = load_model("paper_fish_3d")
    path = tmp_path / "fish.urdf"
    path.write_text(urdf_text(model))
    assert pin.buildModelFromUrdf(str(path)).nq == model.n_joints
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.njnt == model.n_joints  # (MuJoCo fuses a root link without a joint into the world)


def _euler_rate_map(theta: float, phi: float) -> np.ndarray:
    """Body angular velocity per (ψ̇, θ̇, φ̇) for R = Rz(ψ) Ry(θ) Rx(φ)."""
    Rx, Ry = rot_x(phi), rot_y(theta)
    return np.column_stack([Rx.T @ Ry.T @ np.eye(3)[2], Rx.T @ np.eye(3)[1], np.eye(3)[0]])


def _custom_fields(mujoco, m) -> dict[str, object]:
    out: dict[str, object] = {}
    for i in range(m.nnumeric):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_NUMERIC, i)
        data = m.numeric_data[m.numeric_adr[i] : m.numeric_adr[i] + m.numeric_size[i]]
        out[name] = [float(v) for v in data] if len(data) > 1 else float(data[0])
    for i in range(m.ntext):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TEXT, i)
        raw = m.text_data[m.text_adr[i] : m.text_adr[i] + m.text_size[i] - 1]
        out[name] = tomllib.loads(f"v = {raw.decode() if isinstance(raw, bytes) else raw}")["v"]
    return out


def mujoco_difference(model: FishModel) -> dict[str, float]:
    """MuJoCo on the exported MJCF against symfish's water-off D, bias (planar) and weight (6-DOF)."""
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_string(mjcf_text(model))
    d = mujoco.MjData(m)
    want = flat_fields(model_tables(model))
    assert _custom_fields(mujoco, m) == want
    assert m.opt.viscosity == model.water.density_kg_m3 * model.water.kinematic_viscosity_m2_s
    fs = compiled(model, False)
    worst = Worst(model)
    for q, dq in _states(model):
        if model.base == "planar":
            d.qpos[:], d.qvel[:] = q, dq
            J = np.eye(model.n_q)
        else:
            R = rot_z(q[3]) @ rot_y(q[4]) @ rot_x(q[5])
            d.qpos[:], d.qvel[:] = np.concatenate([q[:3], quat_of(R), q[6:]]), 0.0
            J = np.eye(model.n_q)
            J[3:6, 3:6] = _euler_rate_map(q[4], q[5])
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        worst.add("D", evaluate(fs.mass_matrix, q), J.T @ M @ J)
        if model.base == "planar":
            worst.add("bias", evaluate(fs.bias, q, dq), d.qfrc_bias)
        else:
            worst.add("c", evaluate(fs.gravity, q), J.T @ d.qfrc_bias)
    return worst.relative()


@pytest.mark.parametrize("base", ["planar", "6dof"])
@pytest.mark.parametrize("name", MODELS)
def test_mjcf_export_loads_in_mujoco_with_everything(name: str, base: str) -> None:
    worst = mujoco_difference(_model(name, base))
    print(f"MJCF {name} ({base}) vs MuJoCo: " + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))
    assert max(worst.values()) <= RTOL, worst
