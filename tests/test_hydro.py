"""Hydrodynamic generalised forces: hand-computed cases and virtual work."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.special import ellipe

from symfish.compile import compile_dynamics
from symfish.derive import derive_dynamics
from symfish.model import load_model
from symfish.water.hydro import HydroOptions, build_hydro, build_hydro_terms, perimeter_m, trailing_edge_mass

EPS = 1e-9  # tiny |v| regularisation so closed forms hold to ~1e-9


@pytest.fixture(scope="module")
def fish():
    model = load_model("paper_fish")
    dyn = compile_dynamics(derive_dynamics(model))
    return model, dyn


def test_named_function(fish):
    model, dyn = fish
    f = build_hydro(model, dyn)
    assert f.name() == "hydro_forces"
    assert f.name_in() == ["q", "dq"] and f.name_out() == ["Q"]
    assert np.allclose(np.array(f(np.zeros(5), np.zeros(5))), 0.0)


def test_forward_translation_is_skin_friction_only(fish):
    model, dyn = fish
    f = build_hydro(model, dyn, HydroOptions(eps_m_s=EPS))
    U, w = 0.2, model.water
    Q = np.array(f(np.zeros(5), np.array([U, 0, 0, 0, 0]))).ravel()
    expect = (
        -0.5
        * w.density_kg_m3
        * w.friction_coefficient
        * math.pi
        * U**2
        * sum(link.span_m * link.length_m for link in model.links)
    )
    assert Q[0] == pytest.approx(expect, rel=1e-9)
    assert np.allclose(Q[1:], 0.0, atol=1e-12)


def test_lateral_translation_drag_and_trailing_edge(fish):
    model, dyn = fish
    f = build_hydro_terms(model, dyn, HydroOptions(eps_m_s=EPS))
    V, w = 0.1, model.water
    outs = f(np.zeros(5), np.array([0, V, 0, 0, 0]))
    Q_te, Q_drag, Q_fric, F_te, power = (np.array(a).ravel() for a in outs)
    expect_y = (
        -0.5 * w.density_kg_m3 * w.drag_coefficient * V**2 * sum(link.span_m * link.length_m for link in model.links)
    )
    assert Q_drag[1] == pytest.approx(expect_y, rel=1e-9)
    assert np.allclose(Q_fric, 0.0, atol=1e-12)
    # shed momentum: ½ m w² along the headward tangent, applied at the tail tip
    assert F_te[0] == pytest.approx(0.5 * trailing_edge_mass(model) * V**2, rel=1e-9)
    assert F_te[1] == pytest.approx(0.0, abs=1e-12)
    tip_y_moment = 0.0  # the tip lies on the x axis: the forward force has no yaw moment
    assert Q_te[2] == pytest.approx(tip_y_moment, abs=1e-12)
    assert power < 0.0


def test_virtual_work_matches_point_forces(fish):
    """Qᵀ δq equals Σ F·δp with δp from finite differences of the link poses."""
    model, dyn = fish
    f = build_hydro_terms(model, dyn, HydroOptions(trailing_edge=True, drag=False, friction=False))
    rng = np.random.default_rng(1)
    q, dq = rng.normal(size=5) * 0.3, rng.normal(size=5) * 0.3
    Q_te, *_rest = f(q, dq)
    F_te = np.array(_rest[2]).ravel()

    def tip(qq):
        _o, R, _c, centre = (np.array(a) for a in dyn.link_poses(qq))
        return centre[:, -1] - R[:, 6] * model.links[-1].length_m / 2

    dqv = rng.normal(size=5)
    h = 1e-6
    dp = (tip(q + h * dqv) - tip(q - h * dqv)) / (2 * h)
    assert float(np.array(Q_te).ravel() @ dqv) == pytest.approx(float(F_te @ dp), rel=1e-6)


def test_resistive_power_is_dissipative(fish):
    model, dyn = fish
    f = build_hydro_terms(model, dyn, HydroOptions(trailing_edge=False))
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, dq = rng.normal(size=5), rng.normal(size=5)
        assert float(f(q, dq)[4]) <= 0.0


def test_smooth_for_the_optimiser(fish):
    model, dyn = fish
    f = build_hydro(model, dyn)
    q, dq = ca.SX.sym("q", 5), ca.SX.sym("dq", 5)
    J = ca.Function("J", [q, dq], [ca.jacobian(f(q, dq), dq)])
    out = np.array(J(np.zeros(5), np.zeros(5)))
    assert np.isfinite(out).all()


def test_trailing_edge_mean_thrust_is_lighthills(fish):
    """Small-amplitude tail flapping at forward speed U: mean F_te·x = ½ m mean(W² − U² h_x²)."""
    model, dyn = fish
    f = build_hydro_terms(model, dyn, HydroOptions(drag=False, friction=False))
    U, theta0, w = 0.2, 0.05, 2 * math.pi * 1.5
    t = np.linspace(0, 2 * math.pi / w, 400, endpoint=False)
    theta, dtheta = theta0 * np.sin(w * t), theta0 * w * np.cos(w * t)
    Fx, target = [], []
    lt = model.links[-1].length_m
    for th, dth in zip(theta, dtheta, strict=True):
        q = np.array([0, 0, 0, 0, th])  # head on the axis, tail link turned by θ
        dq = np.array([U, 0, 0, 0, dth])
        Fx.append(float(np.array(f(q, dq)[3])[0, 0]))
        W = -lt * math.cos(th) * dth  # lateral tip speed: the tip is at −ℓ(cos θ, sin θ)
        h_x = math.tan(th)  # |slope| of the tail midline (only h_x² enters the thrust)
        target.append(0.5 * trailing_edge_mass(model) * (W**2 - U**2 * h_x**2))
    assert np.mean(Fx) == pytest.approx(np.mean(target), rel=0.02)
    assert np.mean(Fx) > 0  # a flapping tail pushes the fish forward


# --- 3-D sections (issue 13) ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def fish3d():
    model = load_model("paper_fish_3d")
    return model, compile_dynamics(derive_dynamics(model))


def test_3d_translations_meet_the_extent_across_the_flow(fish3d):
    """Straight, level paper_fish_3d translating sideways (y) or up (z), drag only: the force is
    ½ ρ Cd v² Σ ℓ × (depth for sideways motion, width for vertical motion) — per link its extent
    across the flow (the brackets' frames have y up, z to the right: their extents swap)."""
    model, dyn = fish3d
    f = build_hydro(model, dyn, HydroOptions(trailing_edge=False, friction=False, eps_m_s=EPS))
    v, w = 0.1, model.water
    k = 0.5 * w.density_kg_m3 * w.drag_coefficient * v * v
    depth = sum(
        link.length_m * (link.section_m[0] if "bracket" in link.name else link.section_m[1]) for link in model.links
    )
    width = sum(
        link.length_m * (link.section_m[1] if "bracket" in link.name else link.section_m[0]) for link in model.links
    )
    assert depth > 2 * width
    for axis, extent in ((1, depth), (2, width)):
        dq = np.zeros(dyn.n_q)
        dq[axis] = v
        Q = np.array(f(np.zeros(dyn.n_q), dq)).ravel()
        assert Q[axis] == pytest.approx(-k * extent, rel=1e-6)
        assert np.abs(np.delete(Q[:3], axis)).max() <= 1e-9 * k * extent


def test_3d_skin_friction_uses_the_elliptic_perimeter(fish3d):
    """Forward motion: friction ½ ρ Cf U² Σ P ℓ with P = 4 a E(1 − b²/a²) (round: π s; flat: → 2 s_y)."""
    model, dyn = fish3d
    assert perimeter_m((0.05, 0.05)) == math.pi * 0.05
    assert perimeter_m((0.1, 1e-9)) == pytest.approx(0.2, rel=1e-6)
    assert perimeter_m((0.08, 0.05)) == pytest.approx(4 * 0.04 * ellipe(1 - (0.025 / 0.04) ** 2))
    f = build_hydro(model, dyn, HydroOptions(trailing_edge=False, drag=False, eps_m_s=EPS))
    U, w = 0.2, model.water
    dq = np.zeros(dyn.n_q)
    dq[0] = U
    Q = np.array(f(np.zeros(dyn.n_q), dq)).ravel()
    expect = (
        -0.5
        * w.density_kg_m3
        * w.friction_coefficient
        * U**2
        * sum(perimeter_m(link.section_m) * link.length_m for link in model.links)
    )
    assert Q[0] == pytest.approx(expect, rel=1e-6)


def test_3d_trailing_edge_uses_the_added_mass_of_the_motion_direction(fish3d):
    """A straight fish moving forward at U and sideways/up at W: ``F_te = −m U W`` along the normal
    velocity and ``½ m W²`` along the axis, m from the tail's depth (sideways) or its width (up)."""
    model, dyn = fish3d
    terms = build_hydro_terms(model, dyn, HydroOptions(eps_m_s=EPS))
    U, W, w = 0.3, 0.05, model.water
    sy, sz = model.links[-1].section_m
    for axis, extent in ((1, sz), (2, sy)):
        dq = np.zeros(dyn.n_q)
        dq[0], dq[axis] = U, W
        F = np.array(terms(np.zeros(dyn.n_q), dq)[3]).ravel()
        m = w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3 * extent**2
        # straight fish: the tail's axis τ is world +x, so u = U and w_n = W along the axis
        assert F[axis] == pytest.approx(-m * U * W, rel=1e-9)
        assert F[0] == pytest.approx(0.5 * m * W * W, rel=1e-9)
