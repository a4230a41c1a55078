"""symfish's D, h + c and inverse dynamics against Pinocchio (water off).

The same chain is built programmatically in Pinocchio. With standard DH,
``T(i-1, i) = Rz(θ0_i) · Rz(q_i) · F_i`` where ``F_i = Tz(d_i) Tx(a_i) Rx(α_i)``
is the fixed part of row i. Pinocchio's joint i therefore sits in joint i-1's
frame at ``F_{i-1} · Rz(θ0_i)`` (``F_0`` = identity: joint 1 sits on the head's
frame), and link i's inertia, given in DH frame i, is attached to joint i
through ``F_i``. Root joints: PX, PY, RZ (planar) or PX, PY, PZ, RZ, RY, RX
(6-DOF, ``R = Rz(ψ) Ry(θ) Rx(φ)``). Gravity is ``-g`` along world z.

Agreement is the relative error ``max|ours − pin| / max|pin|`` of each matrix
or vector at each state; the worst over all states must be ≤ 1e-10.
"""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from symfish.model import FishModel, load_model  # noqa: E402
from symfish.reference.pinocchio import pinocchio_chain  # noqa: E402
from tests.helpers.derive import chain_model, compiled, evaluate  # noqa: E402

N_STATES = 100
RTOL = 1e-10


def _relative(ours: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(ours - ref)) / np.max(np.abs(ref)))


def compare_with_pinocchio(model: FishModel, seed: int) -> dict[str, float]:
    """Worst relative errors of D, h + c and τ over ``N_STATES`` random states."""
    dyn = compiled(model, water=False)
    pm = pinocchio_chain(model)
    data = pm.createData()
    assert pm.nq == dyn.n_q == pm.nv
    rng = np.random.default_rng(seed)
    worst = {"D": 0.0, "bias": 0.0, "tau": 0.0}
    for _ in range(N_STATES):
        q = rng.uniform(-np.pi, np.pi, dyn.n_q)
        n_position = 2 if model.base == "planar" else 3
        q[:n_position] *= 0.3  # base position (m)
        dq, ddq = rng.normal(size=dyn.n_q), rng.normal(size=dyn.n_q)
        D_pin = pin.crba(pm, data, q).copy()
        D_pin = np.triu(D_pin) + np.triu(D_pin, 1).T  # CRBA fills the upper triangle only
        nle = pin.nonLinearEffects(pm, data, q, dq).copy()
        tau = pin.rnea(pm, data, q, dq, ddq).copy()
        worst["D"] = max(worst["D"], _relative(evaluate(dyn.mass_matrix, q), D_pin))
        worst["bias"] = max(worst["bias"], _relative(evaluate(dyn.bias, q, dq).ravel(), nle))
        worst["tau"] = max(worst["tau"], _relative(evaluate(dyn.inverse_dynamics, q, dq, ddq).ravel(), tau))
    return worst


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_planar_chain_matches_pinocchio(n: int) -> None:
    """General DH rows (θ0, d, α ≠ 0), full inertia tensors, planar base."""
    worst = compare_with_pinocchio(chain_model(n, "planar", seed=10 + n), seed=n)
    print(f"planar n={n}: {worst}")
    assert max(worst.values()) <= RTOL, worst


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_horizontal_planar_chain_matches_pinocchio_and_has_no_gravity(n: int) -> None:
    """A fish with vertical joints only: same agreement, and c = 0 (SPEC §2)."""
    model = chain_model(n, "planar", seed=20 + n, spatial_dh=False)
    worst = compare_with_pinocchio(model, seed=100 + n)
    assert max(worst.values()) <= RTOL, worst
    dyn = compiled(model, water=False)
    q = np.random.default_rng(n).uniform(-np.pi, np.pi, dyn.n_q)
    assert np.max(np.abs(evaluate(dyn.gravity, q))) == 0.0


@pytest.mark.parametrize("n", [1, 2, 3])
def test_6dof_chain_matches_pinocchio_with_gravity(n: int) -> None:
    """Z-Y-X Euler base (PX, PY, PZ, RZ, RY, RX): gravity gives nonzero c."""
    model = chain_model(n, "6dof", seed=30 + n)
    worst = compare_with_pinocchio(model, seed=200 + n)
    print(f"6dof n={n}: {worst}")
    assert max(worst.values()) <= RTOL, worst
    dyn = compiled(model, water=False)
    q = np.random.default_rng(n).uniform(-1.0, 1.0, dyn.n_q)
    assert np.max(np.abs(evaluate(dyn.gravity, q))) > 0.1  # N or N·m: weight ~ 1 N per link


@pytest.mark.parametrize("name", ["paper_fish", "fish_4link"])
def test_bundled_models_match_pinocchio(name: str) -> None:
    worst = compare_with_pinocchio(load_model(name), seed=7)
    assert max(worst.values()) <= RTOL, worst


@pytest.mark.parametrize("variant", ["inertia_at_joint", "offset_dropped", "craig"])
def test_comparison_detects_wrong_dh_mappings(variant: str) -> None:
    """The comparison can fail: each SPEC §1 pitfall gives a clearly different τ."""
    model = chain_model(2, "planar", seed=12)
    pm = pinocchio_chain(model, variant)
    data = pm.createData()
    dyn = compiled(model, water=False)
    rng = np.random.default_rng(0)
    q, dq, ddq = (rng.normal(size=dyn.n_q) for _ in range(3))
    tau = pin.rnea(pm, data, q, dq, ddq)
    assert _relative(evaluate(dyn.inverse_dynamics, q, dq, ddq).ravel(), tau) > 1e-3


@pytest.mark.parametrize("base", ["planar", "6dof"])
def test_coriolis_and_gravity_separately_match_pinocchio(base: str) -> None:
    """h = C(q, dq) dq against nle − g(q), and c against computeGeneralizedGravity."""
    model = chain_model(3, base, seed=40)
    pm = pinocchio_chain(model)
    data = pm.createData()
    dyn = compiled(model, water=False)
    rng = np.random.default_rng(4)
    for _ in range(20):
        q, dq = rng.uniform(-1.2, 1.2, dyn.n_q), rng.normal(size=dyn.n_q)
        g = pin.computeGeneralizedGravity(pm, data, q).copy()
        h_pin = pin.nonLinearEffects(pm, data, q, dq) - g
        h = evaluate(dyn.coriolis_matrix, q, dq) @ dq
        assert _relative(h, h_pin) <= RTOL
        c = evaluate(dyn.gravity, q).ravel()
        assert np.max(np.abs(c - g)) <= RTOL * max(np.max(np.abs(g)), 1.0)  # N, N·m
