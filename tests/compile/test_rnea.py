"""The CasADi recursive Newton–Euler against the Lagrangian inverse dynamics.

:func:`symfish.compile.rnea.build_rnea` is an independent derivation (spatial
vectors, no SymEngine): at random states it must agree with the Lagrangian AD
``build_dynamics(model, water).inverse_dynamics_lagrange`` to 1e-10 relative
(``max|τ_rnea − τ_lag| / max|τ_lag|``), for the bundled models and for general
3-D chains (nonzero d, α, θ0, products of inertia) on planar and 6-DOF bases,
with and without the entrained water (non-round sections: added mass and
inertia differ along y and z, roll added inertia; buoyancy at a centre of
buoyancy away from the COM). It should also be the smaller function.
``Dynamics.inverse_dynamics`` is the same algorithm built from the derivation's
parameters (``rnea_function``): it must equal ``build_rnea`` to rounding.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.compile.rnea import build_rnea, spatial_inertia
from symfish.model import FishModel, load_model, parse_model
from tests.helpers.derive import chain_table

RTOL = 1e-10
N_STATES = 40


def _spatial_chain(n: int, base: str, seed: int) -> FishModel:
    """A random valid n-joint chain with a general DH geometry and non-round sections."""
    return parse_model(chain_table(n, base, seed, widths=True))


def _states(nq: int, seed: int, count: int = N_STATES):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, nq), rng.normal(size=nq), rng.normal(size=nq)


def _worst_error(model: FishModel, water: bool) -> float:
    rnea = build_rnea(model, water)
    lagrange = build_dynamics(model, water).inverse_dynamics_lagrange
    worst = 0.0
    for q, dq, ddq in _states(model.n_q, seed=7):
        ours = np.array(rnea(q, dq, ddq)).ravel()
        ref = np.array(lagrange(q, dq, ddq)).ravel()
        worst = max(worst, float(np.max(np.abs(ours - ref)) / np.max(np.abs(ref))))
    return worst


@pytest.mark.parametrize("water", [False, True])
@pytest.mark.parametrize("name", ["paper_fish", "fish_4link"])
def test_rnea_matches_lagrangian_bundled(name: str, water: bool) -> None:
    assert _worst_error(load_model(name), water) <= RTOL


@pytest.mark.parametrize("water", [False, True])
@pytest.mark.parametrize("base", ["planar", "6dof"])
def test_rnea_matches_lagrangian_spatial_chain(base: str, water: bool) -> None:
    assert _worst_error(_spatial_chain(2, base, seed=3), water) <= RTOL


@pytest.mark.parametrize("water", [False, True])
@pytest.mark.parametrize("base", ["planar", "6dof"])
def test_dynamics_inverse_dynamics_is_the_rnea(base: str, water: bool) -> None:
    """``Dynamics.inverse_dynamics`` (RNEA from ChainParameters) equals ``build_rnea`` (model)."""
    for model in (_spatial_chain(3, base, seed=4), load_model("fish_4link")):
        ours, ref = build_dynamics(model, water).inverse_dynamics, build_rnea(model, water)
        assert ours.name() == "inverse_dynamics"
        for q, dq, ddq in _states(model.n_q, seed=2, count=20):
            a, b = (np.array(f(q, dq, ddq)).ravel() for f in (ours, ref))
            assert np.max(np.abs(a - b)) <= 1e-14 * np.max(np.abs(b))


def test_rnea_ddq_column_is_mass_matrix() -> None:
    """τ is affine in q̈ with slope D: finite differences in q̈ recover D(q) (exactly)."""
    model = load_model("paper_fish")
    rnea, D_fn = build_rnea(model), build_dynamics(model).mass_matrix
    for q, dq, _ in _states(model.n_q, seed=11, count=5):
        base = np.array(rnea(q, dq, np.zeros(model.n_q))).ravel()
        columns = [np.array(rnea(q, dq, e)).ravel() - base for e in np.eye(model.n_q)]
        D = np.array(D_fn(q))
        assert np.max(np.abs(np.column_stack(columns) - D)) <= RTOL * np.max(np.abs(D))


def test_spatial_inertia_energy() -> None:
    """½ Vᵀ M V equals the rigid body's ½ m |v_com|² + ½ ωᵀ I ω plus the water's energy."""
    model = load_model("paper_fish")
    link = model.links[1]
    rng = np.random.default_rng(0)
    w, v = rng.normal(size=3), rng.normal(size=3)
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    v_com = v + np.cross(w, link.com_m)
    expected = 0.5 * link.mass_kg * v_com @ v_com + 0.5 * w @ inertia @ w
    M = spatial_inertia(model, 1, water=False)
    V = np.concatenate([w, v])
    assert np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    assert 0.5 * V @ M @ V == pytest.approx(expected, rel=1e-12)
    assert 0.5 * V @ spatial_inertia(model, 1, water=True) @ V > expected


def test_rnea_function_signature_and_size() -> None:
    for name in ("paper_fish", "fish_4link"):
        model = load_model(name)
        f = build_rnea(model)
        assert isinstance(f, ca.Function) and f.name() == "inverse_dynamics_rnea"
        assert [f.name_in(i) for i in range(3)] == ["q", "dq", "ddq"] and f.name_out(0) == "tau"
        assert f.size1_out(0) == model.n_q
        lagrange = build_dynamics(model).inverse_dynamics_lagrange.n_instructions()
        assert f.n_instructions() < 0.6 * lagrange
    assert build_rnea(load_model("paper_fish")).n_instructions() <= 300
