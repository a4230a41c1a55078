"""The optional terms against textbook cases, in both frames, and their model-file keys.

Each case is a straight fish (q = 0) translating with a given velocity, where
the term's closed form is known; the link-frame wrenches of a 6-DOF fish
(the head-frame pass) equal the world-frame generalised forces with the new
terms on, as for today's terms (tests/swim/test_level_frame.py).
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.infra.errors import ModelError
from symfish.interop.urdf import urdf_text
from symfish.interop.urdf_import import import_urdf
from symfish.model import load_model, parse_model
from symfish.water.fish_terms import frontal_area_m2
from symfish.water.hydro import HydroOptions, build_hydro, build_hydro_terms, build_link_water, perimeter_m
from symfish.water.records import coefficient_names, default_coefficients, with_terms
from symfish.water.skin_friction import laminar_factor, with_friction_law

EPS = 1e-9
OPTS = HydroOptions(eps_m_s=EPS)


def _terms(name: str, model: str = "srl_tendon_fish", law: str | None = None):
    m = with_terms(load_model(model), (name,), law)
    return m, build_dynamics(m)


def _out(model, dyn, dq: np.ndarray, key: str) -> np.ndarray:
    f = build_hydro_terms(model, dyn, OPTS)
    outs = dict(zip(f.name_out(), f(np.zeros(dyn.n_q), dq), strict=True))
    return np.asarray(outs[key]).ravel()


def test_head_form_drag_is_half_rho_cd_a_u_squared() -> None:
    """Hoerner's flat-faced cylinder, C_D 0.8 on the head's frontal area (srl: 0.10 m round): at 0.2 m/s
    forward, ½ · 1000 · 0.8 · π/4 · 0.1² · 0.2² = 0.1257 N backwards."""
    model, dyn = _terms("head_form_drag")
    model = dataclasses.replace(model, water=dataclasses.replace(model.water, extra=(("form_drag_coefficient", 0.8),)))
    assert frontal_area_m2(model) == pytest.approx(math.pi / 4 * 0.1**2)
    dq = np.zeros(dyn.n_q)
    dq[0] = 0.2
    Q = _out(model, dyn, dq, "Q_head_form_drag")
    assert Q[0] == pytest.approx(-0.5 * 1000 * 0.8 * math.pi / 4 * 0.01 * 0.04, rel=1e-9)
    assert Q[0] == pytest.approx(-0.12566, rel=1e-4)
    assert np.allclose(Q[1:], 0, atol=1e-15)  # along the axis, at the nose on the axis: no moment
    dq[0] = -0.2  # backwards: pushes forwards
    assert _out(model, dyn, dq, "Q_head_form_drag")[0] == pytest.approx(0.12566, rel=1e-4)
    dq[:] = 0
    dq[1] = 0.2  # sideways: no axial speed, no form drag
    assert np.allclose(_out(model, dyn, dq, "Q_head_form_drag"), 0, atol=1e-12)


@pytest.mark.parametrize(("law", "power"), [("laminar", 0.25), ("quadratic", 0.5)])
def test_boundary_layer_thinning_raises_friction_by_the_slip_speed(law: str, power: float) -> None:
    """A straight fish at axial U and normal V: friction × (1 + γ V²/U²)^p (laminar ¼, quadratic ½)."""
    model, dyn = _terms("boundary_layer_thinning", law=law)
    gamma = dict(zip(coefficient_names(model), default_coefficients(model), strict=True))["thinning"]
    U, V = 0.15, 0.1
    dq = np.zeros(dyn.n_q)
    dq[0], dq[1] = U, V
    plain = _out(model, dyn, dq, "Q_friction")[0]
    extra = _out(model, dyn, dq, "Q_boundary_layer_thinning")[0]
    assert plain < 0
    assert (plain + extra) / plain == pytest.approx((1 + gamma * V**2 / U**2) ** power, rel=1e-9)
    if law == "laminar":  # the laminar plain friction is Blasius' flat plate: ½ ρ C P · k_i √U · U per wetted length
        w = model.water
        blasius = -sum(
            0.5
            * w.density_kg_m3
            * w.friction_coefficient
            * perimeter_m(link.section_m)
            * laminar_factor(model, i)
            * math.sqrt(U)
            * U
            * link.wetted_m
            for i, link in enumerate(model.links)
        )
        assert plain == pytest.approx(blasius, rel=1e-9)
    dq[1] = 0.0  # no normal motion: no thinning
    assert _out(model, dyn, dq, "Q_boundary_layer_thinning")[0] == pytest.approx(0.0, abs=1e-15)


def test_trailing_edge_stall_halves_the_force_at_the_stall_ratio() -> None:
    """Straight fish at U with lateral W: F_te = (½ m W², −m U W); with the stall term
    F_te / (1 + (W/(κU))²): half at W = κ U, nearly all at W ≪ κ U."""
    model, dyn = _terms("trailing_edge_stall", model="paper_fish")
    kappa = default_coefficients(model)[-1]
    U = 0.2
    for W, share in ((kappa * U, 0.5), (0.1 * kappa * U, 1 / 1.01)):
        dq = np.zeros(dyn.n_q)
        dq[0], dq[1] = U, W
        F_te = _out(model, dyn, dq, "F_te")
        te, stall = _out(model, dyn, dq, "Q_te"), _out(model, dyn, dq, "Q_trailing_edge_stall")
        assert np.max(np.abs(te)) > 1e-3
        np.testing.assert_allclose(te + stall, share * te, rtol=1e-9, atol=1e-15)
        assert F_te[1] < 0 and F_te[0] > 0


def test_swept_area_drag_is_the_axial_part_of_a_swept_frontal_areas_drag() -> None:
    """A straight fish (every section of height h) moving at speed V at angle θ to its axis: a bluff
    body's drag on the swept frontal area h |sin θ| per length is ½ ρ C h |sin θ| V² along −v̂; the term
    is its axial part, ½ ρ C h V² |sin θ| cos θ per length backwards, and nothing across the axis.
    Along the axis (θ = 0) or broadside (θ = 90°) there is none."""
    model, dyn = _terms("swept_area_drag")
    C = dict(zip(coefficient_names(model), default_coefficients(model), strict=True))["swept_drag"]
    rho, V = model.water.density_kg_m3, 0.25
    heights = sum(link.section_m[1] * link.wetted_m for link in model.links)  # ∫ h dl (planar: sway along y)
    for theta in (0.0, math.radians(20), math.radians(45), math.radians(70), math.pi / 2):
        dq = np.zeros(dyn.n_q)
        dq[0], dq[1] = V * math.cos(theta), V * math.sin(theta)
        Q = _out(model, dyn, dq, "Q_swept_area_drag")
        want = -0.5 * rho * C * heights * V**2 * math.sin(theta) * math.cos(theta)
        # abs: the regularised |v_n| ≈ √(v_n² + ε²) leaves ½ ρ C ∫h dl · ε · u ≈ 4e-9 N along the axis
        assert Q[0] == pytest.approx(want, rel=1e-9, abs=1e-8)
        assert np.allclose(Q[1:], 0, atol=1e-12)  # along the axis, on the axis: no sway force, no moment
    dq = np.zeros(dyn.n_q)
    dq[0], dq[1] = -0.2, 0.1  # backwards: the drag pushes forwards
    assert _out(model, dyn, dq, "Q_swept_area_drag")[0] > 0
    assert _out(model, dyn, dq, "Q_swept_area_drag")[0] == pytest.approx(0.5 * rho * C * heights * 0.1 * 0.2, rel=1e-9)


def test_swept_area_drag_on_a_flat_section_uses_the_extent_across_the_motion() -> None:
    """Sections half as wide (frame y) as deep (frame z): a straight fish swaying along y at V while
    moving along its axis at U sweeps the depth s_z, so the term is ½ ρ C s_z V U per length backwards,
    not the width's ½ ρ C s_y V U (the non-round branch, √(s_z² v_y² + s_y² v_z²))."""
    model, _ = _terms("swept_area_drag")
    flat = tuple(dataclasses.replace(link, width_m=link.span_m / 2) for link in model.links)
    model = dataclasses.replace(model, links=flat, sha256=f"{model.sha256}:half-width sections")
    dyn = build_dynamics(model)
    assert all(link.section_m[0] != link.section_m[1] for link in model.links)
    C = dict(zip(coefficient_names(model), default_coefficients(model), strict=True))["swept_drag"]
    U, V = 0.2, 0.1
    dq = np.zeros(dyn.n_q)
    dq[0], dq[1] = U, V
    Q = _out(model, dyn, dq, "Q_swept_area_drag")
    depth = sum(link.section_m[1] * link.wetted_m for link in model.links)
    assert Q[0] == pytest.approx(-0.5 * model.water.density_kg_m3 * C * depth * V * U, rel=1e-9)
    assert np.allclose(Q[1:], 0, atol=1e-12)


@pytest.mark.parametrize(
    "term", ["head_form_drag", "boundary_layer_thinning", "trailing_edge_stall", "fin_separation", "swept_area_drag"]
)
def test_link_frame_wrenches_equal_the_world_frame_with_each_term(term: str) -> None:
    model, dyn = _terms(term, model="paper_fish_3d")
    nq, nj = dyn.n_q, dyn.n_joints
    nc = len(coefficient_names(model))
    qj, u, up, c = ca.SX.sym("qj", nj), ca.SX.sym("u", nq), ca.SX.sym("up", 3), ca.SX.sym("c", nc)
    zero_a, none = ca.SX.zeros(nq), ca.SX.zeros(6, nj + 1)
    twists = dyn.inverse_dynamics_body(qj, u, zero_a, up, none)[1]
    w = build_link_water(model, coefficients=True)(twists, c)
    pushed = dyn.inverse_dynamics_body(qj, u, zero_a, up, none)[0] - dyn.inverse_dynamics_body(qj, u, zero_a, up, w)[0]
    world = build_hydro(model, dyn, coefficients=True)(ca.vertcat(ca.SX.zeros(6), qj), u, c)
    only = build_hydro(with_terms(model, ()), dyn, coefficients=True)(ca.vertcat(ca.SX.zeros(6), qj), u, c[:4])
    f = ca.Function("f", [qj, u, up, c], [pushed, world, world - only])
    rng = np.random.default_rng(11)
    for _ in range(4):
        got, want, part = (
            np.asarray(v).ravel()
            for v in f(rng.normal(size=nj) * 0.6, rng.normal(size=nq), [0, 0, 1], default_coefficients(model))
        )
        assert np.max(np.abs(part)) > 1e-4  # the term loads the fish
        assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


def test_terms_and_their_keys_are_read_and_checked() -> None:
    text = re.sub(r"\nterms = .*\n", "\n", Path(load_model("srl_tendon_fish").path).read_text())  # none named
    named = text.replace(
        "[water]\n", '[water]\nterms = ["head_form_drag", "trailing_edge_stall"]\nform_drag_coefficient = 0.7\n', 1
    )
    model = parse_model(tomllib.loads(named), "fish.toml")
    assert model.water.terms == ("head_form_drag", "trailing_edge_stall")
    assert coefficient_names(model)[4:] == ("form_drag", "stall_ratio")
    assert list(default_coefficients(model)[4:]) == [0.7, 1.5]  # the file's, then the default
    with pytest.raises(ModelError) as err:
        parse_model(tomllib.loads(named.replace("= 0.7", "= 7.0")), "fish.toml")
    assert "water.form_drag_coefficient" in str(err.value) and "7.0" in str(err.value)
    with pytest.raises(ModelError) as err:  # a term's key without the term
        parse_model(tomllib.loads(text.replace("[water]\n", "[water]\nform_drag_coefficient = 0.7\n", 1)), "f.toml")
    assert "form_drag_coefficient" in str(err.value)
    assert with_friction_law(load_model("fish_4link"), "laminar").water.terms == ()  # a law adds no term


def test_a_model_with_terms_round_trips_through_urdf(tmp_path) -> None:
    """The [water] table stays plain keys: the URDF extension carries the terms and their coefficients."""
    text = Path(load_model("fish_4link").path).read_text()
    named = text.replace("[water]\n", '[water]\nterms = ["head_form_drag"]\nform_drag_coefficient = 0.7\n', 1)
    model = parse_model(tomllib.loads(named), str(tmp_path / "f.toml"))
    (tmp_path / "f.urdf").write_text(urdf_text(model))
    back = import_urdf(tmp_path / "f.urdf").model
    assert back.water.terms == ("head_form_drag",) and back.water.extra == (("form_drag_coefficient", 0.7),)
    plain = load_model("fish_4link")
    (tmp_path / "p.urdf").write_text(urdf_text(plain))
    assert "terms" not in (tmp_path / "p.urdf").read_text()  # a model naming none writes what it did
    assert import_urdf(tmp_path / "p.urdf").model.water == plain.water
