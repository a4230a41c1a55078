"""Skin friction that follows the Reynolds number: ITTC-57, the Prandtl–Schlichting transition joined to
Blasius, Hoerner's form factor — against textbook values, and swum by the hydrodynamics."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.infra.errors import ModelError
from symfish.model import bundled_model_path, load_model, parse_model
from symfish.water import friction_laws as fl
from symfish.water.hydro import HydroOptions, build_hydro, build_hydro_terms, perimeter_m
from symfish.water.records import record, with_terms
from symfish.water.skin_friction import form_factor, laminar_factor, link_span_m, mean_law_speed, with_friction_law

EPS = 1e-9
OPTS = HydroOptions(eps_m_s=EPS, drag=False, trailing_edge=False)


def test_ittc57_line_at_textbook_reynolds_numbers() -> None:
    """0.075/(log₁₀ Re − 2)²: Re = 1e6 → 0.075/16 = 0.0046875; 1e7 → 0.003; 1e9 → 0.075/49 = 0.001531."""
    assert fl.ittc57(1e6) == pytest.approx(0.0046875, rel=1e-6)
    assert fl.ittc57(1e6) == pytest.approx(0.00469, abs=5e-6)
    assert fl.ittc57(1e7) == pytest.approx(0.003, rel=1e-8)
    assert fl.ittc57(1e9) == pytest.approx(0.075 / 49, rel=1e-12)


def test_blasius_and_prandtl_schlichting_and_their_transition() -> None:
    """Blasius' mean 1.328/√Re (1e6: 0.001328); Prandtl–Schlichting 0.455/(log Re)^2.58 − 1700/Re (1e6: 0.00277,
    Schlichting's transition curve); the transition law is Blasius where the layer is laminar, P–S beyond."""
    assert fl.blasius_mean(1e6) == pytest.approx(1.328e-3, rel=1e-6)
    assert fl.prandtl_schlichting(1e6) == pytest.approx(0.455 / 6**2.58 - 1.7e-3, rel=1e-6)
    assert fl.prandtl_schlichting(1e6) == pytest.approx(2.77e-3, abs=1e-5)
    for re in (1e4, 5e4, 1e5, 3e5):  # laminar: P–S is far below Blasius (negative at 1e5)
        assert fl.transition(re) == pytest.approx(fl.blasius_mean(re), rel=1e-5)
    for re in (1e6, 1e7, 1e8):
        assert fl.transition(re) == pytest.approx(fl.prandtl_schlichting(re), rel=1e-5)
    crossing = fl.transition(5e5)  # where the two meet the join is at most δ/2 above the larger
    assert max(fl.blasius_mean(5e5), fl.prandtl_schlichting(5e5)) <= crossing
    assert crossing <= max(fl.blasius_mean(5e5), fl.prandtl_schlichting(5e5)) + fl.TRANSITION_SHARPNESS / 2


def test_laws_take_casadi_and_are_smooth_at_rest() -> None:
    re = ca.SX.sym("re")
    for law in (fl.ittc57, fl.transition):
        f = ca.Function("f", [re], [law(re), ca.jacobian(law(re), re)])
        for value in (0.0, 50.0, 100.0, 1e6):
            v, d = (float(x) for x in f(value))
            assert math.isfinite(v) and math.isfinite(d) and v > 0
        assert float(f(1e6)[0]) == pytest.approx(law(1e6), rel=1e-14)


def test_hoerner_form_factor() -> None:
    """1 + 1.5 (d/L)^1.5 + 7 (d/L)³: d/L = 0.2 → 1.1902; srl_tendon_fish (0.10 m head, 0.551 m long) → 1.158."""
    assert fl.hoerner_form_factor(0.2, 1.0) == pytest.approx(1 + 1.5 * 0.2**1.5 + 7 * 0.008, rel=1e-12)
    assert fl.hoerner_form_factor(0.2, 1.0) == pytest.approx(1.1902, abs=1e-4)
    assert form_factor(load_model("srl_tendon_fish")) == pytest.approx(fl.hoerner_form_factor(0.10, 0.551), rel=1e-9)


@pytest.fixture(scope="module")
def srl():
    model = with_terms(load_model("srl_tendon_fish"), ())  # friction alone (the file names form drag)
    return model, build_dynamics(model)


def _glide(model, dyn, U: float, c: np.ndarray | None = None) -> float:
    dq = np.zeros(dyn.n_q)
    dq[0] = U
    if c is None:
        return float(np.array(build_hydro(model, dyn, OPTS)(np.zeros(dyn.n_q), dq)).ravel()[0])
    f = build_hydro(model, dyn, OPTS, coefficients=True)
    return float(np.array(f(np.zeros(dyn.n_q), dq, c)).ravel()[0])


@pytest.mark.parametrize("law", ["ittc57", "transition"])
def test_straight_glide_is_the_laws_body_friction(srl, law: str) -> None:
    """Uniform section s over the body length L, gliding at U: the links' differences telescope to the
    body's ``½ ρ U² (1 + k) C_F(U L/ν) π s L`` (the textbook mean-coefficient drag; every link wetted over
    its whole length, the fin's too)."""
    model, dyn = srl
    uniform = tuple(dataclasses.replace(k, span_m=0.1, wetted_length_m=None) for k in model.links)
    m = with_friction_law(dataclasses.replace(model, links=uniform), law)
    L, w = sum(k.length_m for k in m.links), m.water
    for U in (0.05, 0.15, 0.6):
        cf = fl.MEAN_LAWS[law](U * L / w.kinematic_viscosity_m2_s)
        expect = -0.5 * w.density_kg_m3 * U**2 * form_factor(m) * cf * math.pi * 0.1 * L
        assert _glide(m, dyn, U) == pytest.approx(expect, rel=1e-9)


def test_ittc_friction_grows_as_its_line_says_and_its_coefficient_scales_it(srl) -> None:
    model, dyn = srl
    m = with_friction_law(model, "ittc57")
    nu, L = m.water.kinematic_viscosity_m2_s, sum(k.length_m for k in m.links)
    ratio = _glide(m, dyn, 0.2) / _glide(m, dyn, 0.1)
    assert 3.0 < ratio < 4.0  # between laminar 2^1.5 = 2.83 and quadratic 4
    # head link alone has x_a = 0: its force ratio is exactly 4 C_F(0.2 ℓ/ν)/C_F(0.1 ℓ/ν)
    head = 0.5 * m.water.density_kg_m3 * perimeter_m(m.links[0].section_m) * m.links[0].length_m
    phi = ca.Function("phi", [], [mean_law_speed(m, 0, ca.SX(0.2**2), EPS**2)])
    assert float(phi()["o0"]) * 0.2 * head == pytest.approx(
        head * 0.04 * form_factor(m) * fl.ittc57(0.2 * m.links[0].length_m / nu), rel=1e-9
    )
    assert L > 0
    c = np.array([r.value for r in (record(m, "added_mass"), record(m, "drag"))] + [2.5, 1.0])
    assert _glide(m, dyn, 0.1, c) == pytest.approx(2.5 * _glide(m, dyn, 0.1), rel=1e-12)


def test_blasius_mean_by_difference_is_the_laminar_law(srl) -> None:
    """The per-link difference of Blasius' mean law is Blasius' local law integrated over the link (the
    laminar law's closed form), to the Reynolds-number floor's 1e-4."""
    model, _ = srl
    nu, U = model.water.kinematic_viscosity_m2_s, 0.3
    for i in range(1, len(model.links)):
        xa, xb = link_span_m(model, i)  # the wetted part's arc length from the nose (the fin's: behind a gap)
        diff = (xb * fl.blasius_mean(U * xb / nu) - xa * fl.blasius_mean(U * xa / nu)) / model.links[i].wetted_m * U
        assert diff == pytest.approx(laminar_factor(model, i) * math.sqrt(U), rel=1e-4)


def test_thinning_under_ittc_evaluates_the_line_at_the_slip_speed(srl) -> None:
    model = with_terms(load_model("srl_tendon_fish"), ("boundary_layer_thinning",), "ittc57")
    dyn = srl[1]
    gamma = record(model, "thinning").value
    U, V = 0.15, 0.1
    dq = np.zeros(dyn.n_q)
    dq[0], dq[1] = U, V
    f = build_hydro_terms(model, dyn, HydroOptions(eps_m_s=EPS))
    out = dict(zip(f.name_out(), f(np.zeros(dyn.n_q), dq), strict=True))
    plain, extra = float(out["Q_friction"][0]), float(out["Q_boundary_layer_thinning"][0])
    slip = math.sqrt(U**2 + gamma * V**2)
    nu, w = model.water.kinematic_viscosity_m2_s, model.water
    x = [link_span_m(model, i) for i in range(len(model.links))]  # each link's wetted (x_a, x_b)

    def force(speed: float) -> float:  # Σ ½ ρ C P (x_b C_F − x_a C_F)(1 + k) · speed · U  (straight: u = U)
        return -sum(
            0.5
            * w.density_kg_m3
            * w.friction_coefficient
            * perimeter_m(k.section_m)
            * form_factor(model)
            * (x[i][1] * fl.ittc57(speed * x[i][1] / nu) - x[i][0] * fl.ittc57(speed * x[i][0] / nu))
            * speed
            * U
            for i, k in enumerate(model.links)
        )

    assert plain == pytest.approx(force(U), rel=1e-9)
    assert plain + extra == pytest.approx(force(slip), rel=1e-9)


def _water_text(**changes: object) -> dict:
    data = tomllib.loads(bundled_model_path("srl_tendon_fish").read_text(encoding="utf-8"))
    data["water"].update(changes)
    return data


@pytest.mark.parametrize("law", ["ittc57", "transition"])
def test_model_file_names_the_law_and_its_coefficient_range(law: str) -> None:
    m = parse_model(_water_text(friction_law=law, friction_coefficient=2.0))
    assert m.water.friction_law == law
    assert record(m, "friction").range == (0.5, 5.0) and "smooth body" in record(m, "friction").spec.source
    with pytest.raises(ModelError) as err:
        parse_model(_water_text(friction_law="ittc"))
    assert "water.friction_law" in str(err.value) and "ittc57" in str(err.value)
