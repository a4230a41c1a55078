"""compile_dynamics: the AD Coriolis matrix against the symbolic one, and its structure.

C and h are built by CasADi AD from the translated D (``christoffel_ad``);
the symbolic ``SymbolicDynamics.C`` / ``h`` (translated here on their own)
must give the same numbers, and ``Ḋ − 2C`` must be skew-symmetric.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.functions import FUNCTION_NAMES, christoffel_ad, compile_dynamics
from symfish.compile.translate import to_casadi
from symfish.derive.dynamics import derive_dynamics
from symfish.model import bundled_models, load_model

RTOL = 1e-12


def _symbolic_c_and_h(sym):
    nq = sym.n_q
    q, dq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq)
    symbols = {str(k): v for k, v in sym.params.values.items()}
    symbols.update({str(s): q[i] for i, s in enumerate(sym.kin.q)})
    symbols.update({str(s): dq[i] for i, s in enumerate(sym.kin.dq)})
    flat = to_casadi(list(sym.C) + list(sym.h), symbols)
    C = ca.reshape(ca.vertcat(*flat[: nq * nq]), nq, nq).T
    return ca.Function("sym", [q, dq], [C, ca.vertcat(*flat[nq * nq :])])


@pytest.mark.parametrize("water", [True, False])
@pytest.mark.parametrize("name", bundled_models())
def test_ad_coriolis_equals_symbolic(name: str, water: bool) -> None:
    sym = derive_dynamics(load_model(name), water=water)
    dyn, ref = compile_dynamics(sym), _symbolic_c_and_h(sym)
    gravity = dyn.gravity
    rng = np.random.default_rng(4)
    for _ in range(20):
        q, dq = rng.uniform(-np.pi, np.pi, sym.n_q), rng.normal(size=sym.n_q)
        C_ref, h_ref = (np.array(x) for x in ref(q, dq))
        C = np.array(dyn.coriolis_matrix(q, dq))
        assert np.max(np.abs(C - C_ref)) <= RTOL * np.max(np.abs(C_ref))
        h = np.array(dyn.bias(q, dq)) - np.array(gravity(q))
        assert np.max(np.abs(h - h_ref)) <= RTOL * np.max(np.abs(h_ref))
        np.testing.assert_allclose(C @ dq, h.ravel(), rtol=1e-10, atol=1e-13 * np.max(np.abs(h)))


@pytest.mark.parametrize("name", bundled_models())
def test_ad_h_equals_symbolic_h(name: str) -> None:
    """The AD ``h`` (used in ``bias`` beyond SYMBOLIC_H_MAX_JOINTS joints) equals ``sym.h``."""
    sym = derive_dynamics(load_model(name))
    nq, ref = sym.n_q, _symbolic_c_and_h(sym)
    q, dq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq)
    D = compile_dynamics(sym).mass_matrix(q)
    upper = ca.vertcat(*[D[i, j] for i in range(nq) for j in range(i, nq)])
    ad = ca.Function("ad", [q, dq], list(christoffel_ad(upper, q, dq)))
    rng = np.random.default_rng(9)
    for _ in range(20):
        q0, dq0 = rng.uniform(-np.pi, np.pi, nq), rng.normal(size=nq)
        (C, h), (C_ref, h_ref) = ([np.array(x) for x in f(q0, dq0)] for f in (ad, ref))
        assert np.max(np.abs(h - h_ref)) <= RTOL * np.max(np.abs(h_ref))
        assert np.max(np.abs(C - C_ref)) <= RTOL * np.max(np.abs(C_ref))


def test_ddot_minus_2c_is_exactly_skew_and_d_exactly_symmetric() -> None:
    dyn = compile_dynamics(derive_dynamics(load_model("fish_4link")))
    nq = dyn.n_q
    q, dq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq)
    D = dyn.mass_matrix(q)
    Ddot = ca.reshape(ca.jtimes(ca.vec(D), q, dq), nq, nq)
    N = ca.Function("N", [q, dq], [Ddot - 2 * dyn.coriolis_matrix(q, dq), D])
    rng = np.random.default_rng(8)
    for _ in range(10):
        Nv, Dv = (np.array(x) for x in N(rng.normal(size=nq), rng.normal(size=nq)))
        assert np.max(np.abs(Nv + Nv.T)) <= 1e-14 * np.max(np.abs(Nv))
        np.testing.assert_array_equal(Dv, Dv.T)


def test_function_names_and_sizes_are_unchanged() -> None:
    dyn = compile_dynamics(derive_dynamics(load_model("paper_fish")))
    assert set(dyn.functions) == {*FUNCTION_NAMES, "inverse_dynamics_lagrange"}
    io = {
        name: ([f.name_in(i) for i in range(f.n_in())], [f.name_out(i) for i in range(f.n_out())])
        for name, f in dyn.functions.items()
    }
    assert io["coriolis_matrix"] == (["q", "dq"], ["C"])
    assert io["bias"] == (["q", "dq"], ["bias"])
    assert io["inverse_dynamics"] == (["q", "dq", "ddq"], ["tau"])
    assert io["inverse_dynamics_lagrange"] == (["q", "dq", "ddq"], ["tau"])
    assert io["forward_dynamics"] == (["q", "dq", "tau"], ["ddq"])
    sizes = dyn.instructions()
    assert sizes["bias"] < sizes["coriolis_matrix"]  # h is never formed as C q̇
