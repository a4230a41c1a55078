"""Structural properties of the derived dynamics, with water on and off (hypothesis).

Models: the bundled fish (with and without entrained water), a general
3-joint planar-base chain and a 2-joint 6-DOF chain (buoyancy ≠ weight, so
c ≠ 0). States: angles in [-π, π] rad (6-DOF pitch in [-1.2, 1.2]), base
positions in [-1, 1] m, speeds in
[-3, 3] rad/s (m/s), accelerations in [-5, 5]. Tolerances are relative to the
size of the quantities compared and stated per test.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import symengine as se
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from symfish.derive.dynamics import christoffel
from symfish.model import FishModel, load_model
from tests.helpers.derive import chain_model, compiled, derived, evaluate, symbolic_evaluator

MAX_NQ = 9
PITCH_MAX = 1.2  # rad: 6-DOF states keep |pitch| ≤ 1.2 (cond(D) ≲ 1e4 for these chains)
SETTINGS = settings(max_examples=20, deadline=None)

MODELS = {
    "paper_fish": lambda: load_model("paper_fish"),
    "fish_4link": lambda: load_model("fish_4link"),
    "planar3": lambda: chain_model(3, "planar", seed=61),
    "6dof2": lambda: chain_model(2, "6dof", seed=62),
}
CASES = [(name, water) for name in MODELS for water in (True, False)]


def _model(name: str) -> FishModel:
    return _cached_models.setdefault(name, MODELS[name]())


_cached_models: dict[str, FishModel] = {}


def _vector(lo: float, hi: float):
    elements = st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)
    return arrays(np.float64, MAX_NQ, elements=elements)


def _state(model: FishModel, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nq = model.n_q
    q = q[:nq].copy()
    n_position = 2 if model.base == "planar" else 3
    q[:n_position] /= np.pi  # positions in [-1, 1] m
    if model.base == "6dof":
        q[4] *= PITCH_MAX / np.pi  # stay clear of the Euler singularity at pitch ±π/2
    return q, dq[:nq].copy()


@pytest.mark.parametrize(("name", "water"), CASES)
@SETTINGS
@given(q=_vector(-np.pi, np.pi), dq=_vector(-3.0, 3.0))
def test_mass_matrix_is_symmetric_positive_definite(name, water, q, dq) -> None:
    """The *symbolic* D (before the compiled symmetrisation): |D − Dᵀ| ≤ 1e-13 max|D|; eig > 0."""
    model = _model(name)
    q, dq = _state(model, q, dq)
    D, _, _ = symbolic_evaluator(model, water)(q, dq)
    assert np.max(np.abs(D - D.T)) <= 1e-13 * np.max(np.abs(D))
    eig = np.linalg.eigvalsh((D + D.T) / 2)
    assert eig.min() > 1e-9 * eig.max()
    np.testing.assert_allclose(evaluate(compiled(model, water).mass_matrix, q), D, rtol=1e-12, atol=1e-14)


def _skew_residual_function(model: FishModel, water: bool) -> ca.Function:
    """(q, dq) → (Ḋ − 2C, Ḋ) with Ḋ = ∂D/∂q · q̇ by CasADi forward AD."""
    dyn = compiled(model, water)
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    D = dyn.mass_matrix(q)
    Ddot = ca.reshape(ca.jtimes(ca.vec(D), q, dq), dyn.n_q, dyn.n_q)
    N = Ddot - 2 * dyn.coriolis_matrix(q, dq)
    return ca.Function("skew", [q, dq], [N, Ddot])


@pytest.mark.parametrize(("name", "water"), CASES)
@SETTINGS
@given(q=_vector(-np.pi, np.pi), dq=_vector(-3.0, 3.0))
def test_Ddot_minus_2C_is_skew_symmetric(name, water, q, dq) -> None:
    """|N + Nᵀ| ≤ 1e-12 max(|Ḋ|, |2C|), N = Ḋ − 2C; and N is not zero (no vacuous pass)."""
    model = _model(name)
    q, dq = _state(model, q, dq)
    N, Ddot = (np.array(x) for x in _skew_residual_function(model, water)(q, dq))
    # Rounding acts on the terms that cancel, of size |D|·|q̇| (∂D/∂q ~ D for trig
    # dependence), even when Ḋ and C themselves are tiny (e.g. q̇ = (1, 1e-27, …)).
    D = np.array(compiled(model, water).mass_matrix(q))
    terms = np.max(np.abs(D)) * np.max(np.abs(dq))
    scale = max(np.max(np.abs(Ddot)), np.max(np.abs(N - Ddot)), terms, 1e-300)
    assert np.max(np.abs(N + N.T)) <= 1e-12 * scale
    if np.max(np.abs(dq[-model.n_joints :])) > 0.1:
        assert np.max(np.abs(N)) > 1e-6 * scale


@pytest.mark.parametrize(("name", "water"), CASES)
@SETTINGS
@given(q=_vector(-np.pi, np.pi), dq=_vector(-3.0, 3.0), ddq=_vector(-5.0, 5.0))
def test_inverse_dynamics_is_D_ddq_plus_bias(name, water, q, dq, ddq) -> None:
    """The compiled inverse_dynamics (recursive Newton–Euler) vs D ddq + bias and the symbolic D, h, c: 1e-10."""
    model = _model(name)
    q, dq = _state(model, q, dq)
    ddq = ddq[: model.n_q]
    dyn = compiled(model, water)
    tau = evaluate(dyn.inverse_dynamics, q, dq, ddq).ravel()
    expected = evaluate(dyn.mass_matrix, q) @ ddq + evaluate(dyn.bias, q, dq).ravel()
    assert np.max(np.abs(tau - expected)) <= 1e-10 * max(np.max(np.abs(expected)), 1e-12)
    D, h, c = symbolic_evaluator(model, water)(q, dq)
    assert np.max(np.abs(tau - (D @ ddq + h + c))) <= 1e-10 * max(np.max(np.abs(expected)), 1e-12)


@pytest.mark.parametrize(("name", "water"), CASES)
@SETTINGS
@given(q=_vector(-np.pi, np.pi), dq=_vector(-3.0, 3.0), ddq=_vector(-5.0, 5.0))
def test_forward_dynamics_inverts_inverse_dynamics(name, water, q, dq, ddq) -> None:
    """|FD(q, dq, ID(q, dq, ddq)) − ddq| ≤ 1e-12 cond(D) max|ddq| (a linear solve)."""
    model = _model(name)
    q, dq = _state(model, q, dq)
    ddq = ddq[: model.n_q]
    dyn = compiled(model, water)
    tau = evaluate(dyn.inverse_dynamics, q, dq, ddq)
    back = evaluate(dyn.forward_dynamics, q, dq, tau).ravel()
    cond = np.linalg.cond(evaluate(dyn.mass_matrix, q))
    assert np.max(np.abs(back - ddq)) <= 1e-12 * cond * max(np.max(np.abs(ddq)), 1.0)


def _power_function(model: FishModel, water: bool) -> ca.Function:
    """(q, dq, ddq) → (dE/dt, q̇ᵀτ, T − ½ q̇ᵀ D q̇) by CasADi AD of the energy function."""
    dyn = compiled(model, water)
    q, dq, ddq = (ca.SX.sym(s, dyn.n_q) for s in ("q", "dq", "ddq"))
    T, P = dyn.energy(q, dq)
    E = T + P
    dE = ca.jtimes(E, q, dq) + ca.jtimes(E, dq, ddq)
    power = ca.dot(dq, dyn.inverse_dynamics(q, dq, ddq))
    kinetic_gap = T - 0.5 * ca.dot(dq, dyn.mass_matrix(q) @ dq)
    return ca.Function("power", [q, dq, ddq], [dE, power, kinetic_gap])


@pytest.mark.parametrize(("name", "water"), CASES)
@SETTINGS
@given(q=_vector(-np.pi, np.pi), dq=_vector(-3.0, 3.0), ddq=_vector(-5.0, 5.0))
def test_power_balance(name, water, q, dq, ddq) -> None:
    """d(T + P)/dt = q̇ᵀτ (relative 1e-10 of |q̇|·|τ|) and T = ½ q̇ᵀ D q̇ (relative 1e-12)."""
    model = _model(name)
    q, dq = _state(model, q, dq)
    ddq = ddq[: model.n_q]
    dE, power, gap = (float(x) for x in _power_function(model, water)(q, dq, ddq))
    dyn = compiled(model, water)
    tau = evaluate(dyn.inverse_dynamics, q, dq, ddq).ravel()
    assert abs(dE - power) <= 1e-10 * max(np.linalg.norm(dq) * np.linalg.norm(tau), 1e-12)
    T = float(dyn.energy(q, dq)[0])
    assert abs(gap) <= 1e-12 * max(T, 1e-12)


def _rk4_energy_drift(model: FishModel, water: bool, x0: np.ndarray, dt: float, steps: int) -> float:
    """Max |E(t) − E(0)| / T(0) along a passive (τ = 0) RK4 simulation."""
    dyn = compiled(model, water)
    nq = dyn.n_q
    x = ca.SX.sym("x", 2 * nq)

    def f(state):
        q, dq = state[:nq], state[nq:]
        return ca.vertcat(dq, dyn.forward_dynamics(q, dq, ca.DM.zeros(nq)))

    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    step = ca.Function("rk4", [x], [x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    trajectory = np.array(step.mapaccum(steps)(x0))
    states = np.column_stack([x0, trajectory])
    T, P = dyn.energy.map(steps + 1)(states[:nq], states[nq:])
    E = np.array(T).ravel() + np.array(P).ravel()
    return float(np.max(np.abs(E - E[0])) / float(np.array(T).ravel()[0]))


@pytest.mark.parametrize(
    ("name", "water"),
    [("paper_fish", False), ("6dof2", False), ("planar3", False), ("paper_fish", True), ("6dof2", True)],
)
def test_energy_is_conserved_in_a_passive_simulation(name, water) -> None:
    """τ = 0 for 1 s, RK4 with dt = 1 ms: relative energy drift ≤ 1e-6 (RK4 error ~ dt⁴)."""
    model = _model(name)
    nq = model.n_q
    rng = np.random.default_rng(5)
    x0 = np.concatenate([rng.uniform(-0.5, 0.5, nq), rng.uniform(-1.0, 1.0, nq)])
    drift = _rk4_energy_drift(model, water, x0, dt=1e-3, steps=1000)
    assert drift <= 1e-6, drift


def test_energy_drift_check_can_fail() -> None:
    """The same check on a far too coarse step (dt = 0.2 s) does see the integration error."""
    model = _model("paper_fish")
    nq = model.n_q
    x0 = np.concatenate([np.full(nq, 0.3), np.full(nq, 2.0)])
    assert _rk4_energy_drift(model, False, x0, dt=0.2, steps=5) > 1e-6


@pytest.mark.parametrize("water", [True, False])
def test_christoffel_symbols_reproduce_h_for_the_paper_fish(water) -> None:
    """h_i = Σ_km h_ikm q̇_k q̇_m (SPEC eq 3) at random states: relative 1e-12."""
    model = load_model("paper_fish")
    dyn = derived(model, water)
    coeffs = christoffel(dyn)
    nq = dyn.n_q
    flat = [coeffs[i][k][m] for i in range(nq) for k in range(nq) for m in range(nq)]
    f = se.Lambdify(list(dyn.kin.q), flat, cse=True)
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, dq = rng.uniform(-np.pi, np.pi, nq), rng.normal(size=nq)
        H = np.asarray(f(q), dtype=float).reshape(nq, nq, nq)
        h_christoffel = np.einsum("ikm,k,m->i", H, dq, dq)
        _, h, _ = symbolic_evaluator(model, water)(q, dq)
        assert np.max(np.abs(h)) > 1e-4
        assert np.max(np.abs(h_christoffel - h)) <= 1e-12 * np.max(np.abs(h))
        C = evaluate(compiled(model, water).coriolis_matrix, q, dq)
        assert np.max(np.abs(C @ dq - h)) <= 1e-12 * np.max(np.abs(h))


def _forward_dynamics_error(solve: str, pitch: float) -> tuple[float, float]:
    """Max |FD(ID(ddq)) − ddq| and cond(D) for the 6-DOF chain at rest with the given pitch.

    ``solve``: "compiled" (symfish's forward_dynamics) or "ldl" (CasADi's
    symbolic LDLᵀ on the same D and bias, a backward-stable solve for SPD D).
    """
    model = _model("6dof2")
    dyn = compiled(model, False)
    nq = dyn.n_q
    q0, zero, ddq = np.zeros(nq), np.zeros(nq), np.ones(nq)
    q0[4] = pitch
    tau = evaluate(dyn.inverse_dynamics, q0, zero, ddq)
    if solve == "compiled":
        back = evaluate(dyn.forward_dynamics, q0, zero, tau)
    else:
        q, dq, t = (ca.SX.sym(s, nq) for s in ("q", "dq", "tau"))
        Dl, LT, p = ca.ldl(dyn.mass_matrix(q))
        x = ca.ldl_solve(t - dyn.bias(q, dq), Dl, LT, p)
        back = evaluate(ca.Function("fd_ldl", [q, dq, t], [x]), q0, zero, tau)
    cond = float(np.linalg.cond(evaluate(dyn.mass_matrix, q0)))
    return float(np.max(np.abs(back.ravel() - ddq))), cond


def test_ldl_solve_meets_the_backward_stable_bound_near_the_pitch_singularity() -> None:
    """Reference for the compiled solve below: an SPD solve achieves error ≤ 1e-12 cond(D) at pitch 1.55."""
    error, cond = _forward_dynamics_error("ldl", 1.55)
    assert cond > 1e6
    assert error <= 1e-12 * cond


def test_forward_dynamics_meets_the_backward_stable_bound_near_the_pitch_singularity() -> None:
    error, cond = _forward_dynamics_error("compiled", 1.55)
    assert error <= 1e-12 * cond
