"""The laminar (Blasius) skin-friction law: closed forms, the U^1.5 scaling, the model field."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest

from symfish.compile import compile_dynamics
from symfish.derive import derive_dynamics
from symfish.infra.errors import ModelError
from symfish.model import bundled_model_path, load_model, parse_model
from symfish.water.hydro import HydroOptions, build_hydro
from symfish.water.records import with_terms
from symfish.water.skin_friction import with_friction_law

EPS = 1e-9  # tiny |v| regularisation so the closed forms hold to ~1e-9


def _laminar(model, spans=None):
    water = dataclasses.replace(model.water, friction_law="laminar", friction_coefficient=1.0)
    links = model.links if spans is None else tuple(dataclasses.replace(k, span_m=spans) for k in model.links)
    return dataclasses.replace(model, water=water, links=links)


@pytest.fixture(scope="module")
def srl():
    model = with_friction_law(with_terms(load_model("srl_tendon_fish"), ()), "quadratic")  # friction alone
    whole = tuple(
        dataclasses.replace(k, wetted_length_m=None, centre_m=(k.length_m / 2, 0.0, 0.0)) for k in model.links
    )
    model = dataclasses.replace(model, links=whole, sha256=f"{model.sha256}:whole")  # every link wetted all along
    return model, compile_dynamics(derive_dynamics(model))


def _forward_force(model, dyn, U: float) -> float:
    f = build_hydro(model, dyn, HydroOptions(eps_m_s=EPS, drag=False, trailing_edge=False))
    dq = np.zeros(dyn.n_q)
    dq[0] = U
    return float(np.array(f(np.zeros(dyn.n_q), dq)).ravel()[0])


def test_straight_glide_is_the_blasius_flat_plate(srl):
    """Uniform span s, body length L: F = ½ ρ U² · (1.328/√Re_L) · π s L (textbook average Cf)."""
    model, dyn = srl
    lam = _laminar(model, spans=0.1)  # friction only: the spans enter only the hydrodynamics here
    U, L, w = 0.15, sum(k.length_m for k in model.links), lam.water
    Re = U * L / w.kinematic_viscosity_m2_s
    expect = -0.5 * w.density_kg_m3 * U**2 * (1.328 / math.sqrt(Re)) * math.pi * 0.1 * L
    assert _forward_force(lam, dyn, U) == pytest.approx(expect, rel=1e-8)


def test_laminar_friction_scales_as_u_to_the_1_5_and_quadratic_as_u_squared(srl):
    model, dyn = srl
    lam = _laminar(model)
    assert _forward_force(lam, dyn, 0.2) / _forward_force(lam, dyn, 0.1) == pytest.approx(2**1.5, rel=1e-8)
    assert _forward_force(model, dyn, 0.2) / _forward_force(model, dyn, 0.1) == pytest.approx(4.0, rel=1e-8)


def test_runtime_friction_coefficient_scales_the_laminar_law(srl):
    model, dyn = srl
    lam = _laminar(model)
    f = build_hydro(lam, dyn, HydroOptions(eps_m_s=EPS, drag=False, trailing_edge=False), coefficients=True)
    dq = np.zeros(dyn.n_q)
    dq[0] = 0.1
    c = np.array([lam.water.added_mass_coefficient, 1.5, 2.5, 1.0])
    Q = float(np.array(f(np.zeros(dyn.n_q), dq, c)).ravel()[0])
    assert Q == pytest.approx(2.5 * _forward_force(lam, dyn, 0.1), rel=1e-12)


def _water_text(**changes: str) -> dict:
    data = tomllib.loads(bundled_model_path("srl_tendon_fish").read_text(encoding="utf-8"))
    data["water"].update(changes)
    return data


def test_friction_law_is_read_and_checked():
    assert load_model("srl_tendon_fish").water.friction_law == "laminar"  # the selected set's (issue 20)
    assert load_model("paper_fish").water.friction_law == "quadratic"  # the default
    assert parse_model(_water_text(friction_law="laminar", friction_coefficient=8.0)).water.friction_law == "laminar"
    with pytest.raises(ModelError) as err:
        parse_model(_water_text(friction_law="turbulent"))
    assert "water.friction_law" in str(err.value) and "turbulent" in str(err.value)
    with pytest.raises(ModelError) as err:  # a Blasius multiple of 8 is no quadratic Cf
        parse_model(_water_text(friction_law="quadratic", friction_coefficient=8.0))
    assert "water.friction_coefficient" in str(err.value)
