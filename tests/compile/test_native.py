"""The native route of compile_dynamics (long chains built in SX from numbers) against the translated one.

Both routes give every named function; at the same chain they must agree to
rounding (1e-12 relative; the linear solve of ``forward_dynamics`` to 1e-12 ×
cond(D)), a 12-joint chain (native by default) must match Pinocchio, and its D
and C keep their structure (symmetric positive definite, ``Ḋ − 2C`` skew).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.functions import FUNCTION_NAMES, compile_dynamics
from symfish.compile.native import NATIVE_MIN_JOINTS
from tests.helpers.derive import chain_model, derived

RTOL = 1e-12
NAMES = (*FUNCTION_NAMES, "inverse_dynamics_lagrange")


def _call(f: ca.Function, state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: np.array(v) for k, v in f.call({k: state[k] for k in f.name_in()}).items()}


def _worst_difference(model, water: bool, seed: int) -> dict[str, float]:
    sym = derived(model, water)
    ours, ref = compile_dynamics(sym, native=True), compile_dynamics(sym, native=False)
    rng = np.random.default_rng(seed)
    worst: dict[str, float] = {}
    for _ in range(10):
        x = rng.uniform(-1.5, 1.5, (4, sym.n_q))
        state = dict(zip(("q", "dq", "ddq", "tau"), x, strict=True))
        cond = np.linalg.cond(np.array(ref.mass_matrix(state["q"])))
        for name in NAMES:
            a, b = _call(ours.functions[name], state), _call(ref.functions[name], state)
            scale = cond if name == "forward_dynamics" else 1.0
            for key in b:
                err = np.max(np.abs(a[key] - b[key]), initial=0.0) / max(np.max(np.abs(b[key]), initial=0.0), 1e-300)
                worst[f"{name}.{key}"] = max(worst.get(f"{name}.{key}", 0.0), err / scale)
    return worst


@pytest.mark.parametrize(
    ("base", "n", "water", "seed"),
    [
        ("planar", 2, True, 1),
        ("planar", 3, False, 2),
        ("planar", 5, True, 3),
        ("6dof", 2, True, 4),
        ("6dof", 3, False, 5),
    ],
)
def test_native_route_equals_translated_route(base: str, n: int, water: bool, seed: int) -> None:
    worst = _worst_difference(chain_model(n, base, seed=80 + seed), water, seed)
    assert len(worst) >= 14 and max(worst.values()) <= RTOL, worst


def test_routes_agree_at_the_threshold_and_it_is_the_default_there() -> None:
    model = chain_model(NATIVE_MIN_JOINTS, "planar", seed=90)
    worst = _worst_difference(model, True, 7)
    assert max(worst.values()) <= RTOL, worst
    default = compile_dynamics(derived(model, True))
    short = compile_dynamics(derived(chain_model(NATIVE_MIN_JOINTS - 1, "planar", seed=91), True))
    # the native bias is the RNEA τ(q, q̇, 0); the translated one is h + c by AD of D, far larger
    assert default.bias.n_instructions() < default.coriolis_matrix.n_instructions() / 10
    assert short.bias.n_instructions() > short.inverse_dynamics.n_instructions() * 2


def test_twelve_joint_chain_matches_pinocchio_and_keeps_its_structure() -> None:
    pin = pytest.importorskip("pinocchio")
    from symfish.reference.pinocchio import pinocchio_chain

    model = chain_model(12, "planar", seed=95)
    dry, pm = compile_dynamics(derived(model, False)), pinocchio_chain(model)
    data, rng = pm.createData(), np.random.default_rng(12)
    for _ in range(20):
        q, dq, ddq = rng.uniform(-np.pi, np.pi, dry.n_q), rng.normal(size=dry.n_q), rng.normal(size=dry.n_q)
        q[:2] *= 0.3
        D_pin = pin.crba(pm, data, q).copy()
        pairs = [
            (np.array(dry.mass_matrix(q)), np.triu(D_pin) + np.triu(D_pin, 1).T),
            (np.array(dry.bias(q, dq)).ravel(), pin.nonLinearEffects(pm, data, q, dq).copy()),
            (np.array(dry.inverse_dynamics(q, dq, ddq)).ravel(), pin.rnea(pm, data, q, dq, ddq).copy()),
            (np.array(dry.inverse_dynamics_lagrange(q, dq, ddq)).ravel(), pin.rnea(pm, data, q, dq, ddq).copy()),
        ]
        for ours, ref in pairs:
            assert np.max(np.abs(ours - ref)) <= 1e-10 * np.max(np.abs(ref))
    dyn = compile_dynamics(derived(model, True))
    assert dyn.n_q == 15
    rng = np.random.default_rng(13)
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    Ddot = ca.Function("Ddot", [q, dq], [ca.jtimes(dyn.mass_matrix(q), q, dq)])
    for _ in range(5):
        x, v = rng.uniform(-np.pi, np.pi, dyn.n_q), rng.normal(size=dyn.n_q)
        D = np.array(dyn.mass_matrix(x))
        assert np.array_equal(D, D.T) and np.min(np.linalg.eigvalsh(D)) > 0.0
        S = np.array(Ddot(x, v)) - 2 * np.array(dyn.coriolis_matrix(x, v))
        assert np.max(np.abs(S + S.T)) <= 1e-12 * np.max(np.abs(S))
        T, _ = (float(e) for e in dyn.energy(x, v))
        assert T == pytest.approx(0.5 * v @ D @ v, rel=1e-12)
