"""The head's added mass as a body of finite length (Lamb's prolate spheroid) and the caudal fin's as a
plate: the coefficients against Lamb's and DNV's tables, the entrained water of srl_tendon_fish's head and
fin, and the dynamics that carry it (the derived Lagrangian against the recursive Newton–Euler pass, the
runtime Cm blend, the trailing-edge mass)."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.compile.rnea import build_rnea
from symfish.derive.params import entrained_water
from symfish.model import load_model
from symfish.swim.coefficients import coefficient_loads
from symfish.water.hydro import build_hydro, trailing_edge_masses
from symfish.water.lamb import fin_reduction, head_water, lamb_coefficients, plate_coefficient
from symfish.water.records import coefficient_names, default_coefficients, with_terms


@pytest.mark.parametrize(
    ("aspect", "k1", "k2", "k_yaw"),
    [
        (2.0, 0.210, 0.704, 0.239),  # Lamb (1932) §373 table; Newman (1977) fig. 4.8
        (4.0, 0.082, 0.860, 0.608),
        (10.0, 0.021, 0.960, 0.883),
    ],
)
def test_lamb_coefficients_match_lambs_table(aspect: float, k1: float, k2: float, k_yaw: float) -> None:
    got = lamb_coefficients(aspect)
    assert got.k1 == pytest.approx(k1, abs=1.5e-3)
    assert got.k2 == pytest.approx(k2, abs=1.5e-3)
    assert got.k_yaw == pytest.approx(k_yaw, abs=1.5e-3)


def test_lamb_limits_sphere_and_slender_body() -> None:
    """Sphere: k₁ = k₂ = ½ (the classical ½ ρV), k' = 0; slender: k₁ → 0, k₂ → 1, k' → 1 (strip theory)."""
    assert lamb_coefficients(1.0) == (0.5, 0.5, 0.0)
    near = lamb_coefficients(1.001)
    assert near.k1 == pytest.approx(0.5, abs=2e-3) and near.k2 == pytest.approx(0.5, abs=2e-3)
    assert near.k_yaw == pytest.approx(0.0, abs=2e-3)
    slender = lamb_coefficients(1000.0)
    assert slender.k1 < 1e-4 and slender.k2 > 0.999 and slender.k_yaw > 0.99
    with pytest.raises(ValueError):
        lamb_coefficients(0.5)


def _srl(terms=("head_added_mass",), cm: float | None = None):
    m = with_terms(load_model("srl_tendon_fish"), terms)
    if cm is not None:
        m = dataclasses.replace(
            m, water=dataclasses.replace(m.water, added_mass_coefficient=cm), sha256=f"{m.sha256}:Cm={cm}"
        )
    return m


def test_srl_head_water_is_lambs_at_its_length_to_height() -> None:
    """Head + body 0.362 m long, 0.10 m high (ℓ/h = 3.62): sway 0.842 of the strip value ¼πρh²ℓ = 2.843 kg,
    yaw 0.561 of its ℓ²/12 moment, surge 0.094 ρV = 0.136 kg; not scaled by the fitted Cm; the tail's strip."""
    model = _srl(cm=0.3)
    w, strip = entrained_water(model, 0), 0.25 * np.pi * 1000 * 0.1**2 * 0.362
    k = lamb_coefficients(3.62)
    assert w.mass_y == pytest.approx(k.k2 * strip, rel=1e-12) and w.mass_y == pytest.approx(2.3935, rel=1e-4)
    assert w.inertia_z == pytest.approx(k.k_yaw * strip * 0.362**2 / 12, rel=1e-12)
    assert w.mass_x == pytest.approx(k.k1 * 1000 * 1.45e-3, rel=1e-12) and w.mass_x == pytest.approx(0.1362, rel=1e-3)
    assert entrained_water(_srl(cm=1.0), 0) == w
    plain = entrained_water(with_terms(load_model("srl_tendon_fish"), ()), 0)  # no term: strip at Cm = 1, no surge
    assert plain.mass_x == 0.0 and plain.mass_y == pytest.approx(strip, rel=1e-12)
    assert entrained_water(model, 1).mass_y == pytest.approx(0.3 * entrained_water(_srl(cm=1.0), 1).mass_y)
    hw = head_water(0.362, (0.1, 0.1), 0.0, 1000.0)  # no volume: the elliptic prism's
    assert hw.mass_x == pytest.approx(k.k1 * 1000 * np.pi / 4 * 0.01 * 0.362, rel=1e-12)


def test_surge_and_sway_inertia_of_the_straight_fish() -> None:
    """At q = 0 the base's surge row of D is the dry mass plus the head's k₁ρV (the tail has no axial added
    mass); the sway row adds the head's Lamb value and the tail's strip values."""
    model = _srl()
    D = np.array(build_dynamics(model).mass_matrix(np.zeros(model.n_q)))
    dry = sum(link.mass_kg for link in model.links)
    assert D[0, 0] == pytest.approx(dry + entrained_water(model, 0).mass_x, rel=1e-12)
    lateral = sum(entrained_water(model, i).mass_y for i in range(len(model.links)))
    assert D[1, 1] == pytest.approx(dry + lateral, rel=1e-12)


def test_lagrangian_and_newton_euler_agree_with_the_head_term() -> None:
    """Two independent assemblies of the dynamics — the derived Lagrangian's AD and the recursive
    Newton–Euler pass from the model's link bodies — agree with the surge added mass in."""
    model = _srl()
    dyn, rnea = build_dynamics(model), build_rnea(model)
    rng = np.random.default_rng(5)
    for _ in range(10):
        q, dq, ddq = rng.uniform(-1, 1, model.n_q), rng.normal(size=model.n_q), rng.normal(size=model.n_q)
        a = np.array(dyn.inverse_dynamics_lagrange(q, dq, ddq)).ravel()
        b = np.array(rnea(q, dq, ddq)).ravel()
        assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))


def test_runtime_cm_blend_scales_only_the_tail() -> None:
    """The swim's D(q; Cm) (blend of the dynamics at Cm = 0 and 1) equals the dynamics derived at that Cm."""
    model = _srl(cm=1.0)
    dyn = build_dynamics(model)
    loads = coefficient_loads(model, dyn)
    c = ca.SX.sym("c", len(coefficient_names(model)))
    q = ca.SX.sym("q", model.n_q)
    f = ca.Function("D", [q, c], [loads.mass_matrix(q, c)])
    ref = build_dynamics(_srl(cm=0.6)).mass_matrix
    qv = np.random.default_rng(3).uniform(-0.5, 0.5, model.n_q)
    cv = np.array([0.6, 1.5, 0.02, 1.0])
    assert np.allclose(np.array(f(qv, cv)), np.array(ref(qv)), rtol=1e-12, atol=1e-14)


def test_plate_coefficient_table_and_limits() -> None:
    """DNV-RP-C205 Table A-2: square 0.579, b/a = 2 0.757, 4 0.872; b/a → ∞ the strip (1)."""
    assert plate_coefficient(1.0) == 0.579 and plate_coefficient(2.0) == 0.757 and plate_coefficient(4.0) == 0.872
    assert plate_coefficient(1e12) == pytest.approx(1.0, abs=1e-9)
    assert 0.830 < plate_coefficient(3.1) < 0.840
    with pytest.raises(ValueError):
        plate_coefficient(0.9)


def test_fin_reduction_of_srl_and_the_slender_limit() -> None:
    """srl's fin plate 0.06 × 0.20: C_A(3.33) (0.06/0.20) = 0.848 × 0.3 = 0.254 (the whole 0.073 m link's:
    0.816 × 0.365 = 0.298); a chord ≫ span → strip."""
    assert fin_reduction(0.06, 0.20) == pytest.approx(plate_coefficient(0.2 / 0.06) * 0.06 / 0.2, rel=1e-12)
    assert fin_reduction(0.06, 0.20) == pytest.approx(0.254, abs=1e-3)
    assert fin_reduction(0.073, 0.20) == pytest.approx(0.298, abs=1e-3)
    assert load_model("srl_tendon_fish").links[-1].wetted_m == 0.06
    assert fin_reduction(100.0, 0.2) == pytest.approx(1.0, abs=2e-3)


def test_fin_term_scales_the_fins_water_and_trailing_edge_mass() -> None:
    model, plain = _srl(("fin_added_mass",)), _srl(())
    k, last = fin_reduction(model.links[-1].wetted_m, 0.20), len(model.links) - 1  # the fin plate, 0.06 × 0.20
    a, b = entrained_water(model, last), entrained_water(plain, last)
    assert a.mass_y == pytest.approx(k * b.mass_y, rel=1e-12) and a.inertia_z == pytest.approx(k * b.inertia_z)
    assert entrained_water(model, 0) == entrained_water(plain, 0)
    assert trailing_edge_masses(model)[0] == pytest.approx(k * trailing_edge_masses(plain)[0], rel=1e-12)
    dyn = build_dynamics(model)
    fixed, runtime = build_hydro(model, dyn), build_hydro(model, dyn, coefficients=True)
    rng = np.random.default_rng(1)
    for _ in range(5):  # the runtime trailing-edge force at the file's coefficients is the file's
        q, dq = rng.uniform(-0.5, 0.5, model.n_q), rng.normal(size=model.n_q)
        assert np.allclose(
            np.array(fixed(q, dq)), np.array(runtime(q, dq, default_coefficients(model))), rtol=1e-12, atol=1e-14
        )
