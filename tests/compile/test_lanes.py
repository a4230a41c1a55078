"""The lane rollout (one state per SIMD lane) against CasADi: every operation it emits, and the
sweep's swims (RK4 and ROS34PW2) against the scalar compiled swim of ``build_integrator``."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.lanes import _BINARY, _UNARY, LaneRollout, UnsupportedOperation, rollout_source
from symfish.studies.ore import SweepSpec, sweep_params
from symfish.swim.fish import build_fish
from symfish.swim.integrator import build_integrator, build_lane_swim

#: values that probe the selects: signed zeros, infinities, NaN, ties
SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, np.inf, -np.inf, np.nan, 2.0, -3.5]


def _ops(a: ca.SX, b: ca.SX) -> list[ca.SX]:
    """One expression per operation the kernel emits (the unary ones of ``a`` where defined)."""
    one = {
        ca.OP_NEG: -a,
        ca.OP_SQ: a**2,
        ca.OP_TWICE: 2 * a,
        ca.OP_INV: 1 / a,
        ca.OP_SQRT: ca.sqrt(a),
        ca.OP_SIN: ca.sin(a),
        ca.OP_COS: ca.cos(a),
        ca.OP_EXP: ca.exp(a),
        ca.OP_LOG: ca.log(a),
        ca.OP_FABS: ca.fabs(a),
        ca.OP_TANH: ca.tanh(a),
        ca.OP_ATAN: ca.atan(a),
        ca.OP_ASIN: ca.asin(a),
        ca.OP_ACOS: ca.acos(a),
        ca.OP_SINH: ca.sinh(a),
        ca.OP_COSH: ca.cosh(a),
        ca.OP_ERF: ca.erf(a),
        ca.OP_FLOOR: ca.floor(a),
        ca.OP_CEIL: ca.ceil(a),
        ca.OP_NOT: ca.logic_not(a),
        ca.OP_SIGN: ca.sign(a),
    }
    two = {
        ca.OP_ADD: a + b,
        ca.OP_SUB: a - b,
        ca.OP_MUL: a * b,
        ca.OP_DIV: a / b,
        ca.OP_POW: a**b,
        ca.OP_ATAN2: ca.atan2(a, b),
        ca.OP_FMIN: ca.fmin(a, b),
        ca.OP_FMAX: ca.fmax(a, b),
        ca.OP_LT: a < b,
        ca.OP_LE: a <= b,
        ca.OP_EQ: a == b,
        ca.OP_NE: a != b,
        ca.OP_AND: ca.logic_and(a, b),
        ca.OP_OR: ca.logic_or(a, b),
        ca.OP_IF_ELSE_ZERO: ca.if_else(a, b, 0, True),
    }
    return list(one.values()) + list(two.values())


def _op_ids(e: ca.SX, x: ca.SX) -> set[int]:
    f = ca.Function("e", [x], [e])
    return {f.instruction_id(k) for k in range(f.n_instructions())} - {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST}


def test_every_operation_equals_casadis_evaluation():
    """Selects and comparisons exactly (NaN, ±0 and ±inf included), arithmetic to the bit, libm
    calls within 4 ulp (libmvec); the table covers every operation the emitter knows."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 0)
    exprs = _ops(x[0], x[1])
    ops = [_op_ids(e, x) for e in exprs]
    assert set(_UNARY) | set(_BINARY) <= set().union(*ops) | {ca.OP_ASSIGN, ca.OP_CONSTPOW}
    s = ca.SX.sym("s", len(exprs))
    init = ca.Function("init", [x, p], [ca.vertcat(*exprs)])
    ident = ca.Function("same", [s, p], [s])
    rng = np.random.default_rng(5)
    pairs = [(a, b) for a in SPECIAL for b in SPECIAL] + [tuple(v) for v in rng.normal(size=(40, 2)) * 3]
    X0 = np.array(pairs).T
    lanes = LaneRollout(init, ident, ident, "ops_test", 1, 1, 2)
    got = lanes(X0, np.zeros((0, X0.shape[1])))[0][:, 0, :].T
    want = np.array([np.asarray(init(c, [])).ravel() for c in X0.T]).T
    libm = {ca.OP_SIN, ca.OP_COS, ca.OP_EXP, ca.OP_LOG, ca.OP_TANH, ca.OP_POW, ca.OP_ATAN2, ca.OP_ATAN}
    libm |= {ca.OP_ASIN, ca.OP_ACOS, ca.OP_SINH, ca.OP_COSH, ca.OP_ERF}
    calls = {k for k, o in enumerate(ops) if o & libm}
    for k in range(len(exprs)):
        g, w = got[k], want[k]
        assert np.array_equal(np.isnan(g), np.isnan(w)), k
        ok = ~np.isnan(w)
        if k in calls:
            finite = ok & np.isfinite(w)
            assert np.array_equal(g[ok & ~finite], w[ok & ~finite]), k
            assert np.all(np.abs(g[finite] - w[finite]) <= 4 * np.spacing(np.abs(w[finite]))), k
        else:
            assert np.array_equal(g[ok], w[ok]), k


def test_an_operation_it_cannot_emit_is_refused():
    x = ca.SX.sym("x")
    f = ca.Function("f", [x, ca.SX.sym("p", 0)], [ca.fmod(x, 3.0)])
    with pytest.raises(UnsupportedOperation):
        rollout_source(f, f, f, "bad", 1, 1, 1)


@pytest.mark.parametrize("method", ["rk4", "rosw"])
def test_lane_swim_equals_the_scalar_compiled_swim(method):
    """Paper fish, 7 grid cells (not a multiple of the vector width), 2 s at the sweep's steps:
    every output within 1e-11 of its largest magnitude, the end states within 1e-11."""
    spec = SweepSpec()
    system = build_fish(spec.model, spec.family, mode="torque").system
    W = sweep_params(spec, np.array([0.6, 1.7, 2.8]), np.array([0.8, 1.5, 2.2]))[:7]
    P = np.stack([system.params(w) for w in W], axis=1)
    X = np.asarray(system.functions["initial"].map(7)(np.zeros((system.n_base, 7)), P))
    dt = 0.01 if method == "rosw" else 0.1 / 11
    lanes = build_lane_swim(system, 2.0, dt, 0.1, method)
    assert lanes is not None
    Y, X_end = lanes(X, P)
    Yr, Xr = build_integrator(system, 2.0, dt, 0.1, True, batch=7, method=method)(X, P)
    Yr = np.asarray(Yr).reshape(Y.shape[2], 7, -1).transpose(1, 2, 0)
    scale = np.abs(Yr).max(axis=(0, 1), keepdims=True) + 1e-300
    assert np.all(np.abs(Y - Yr) <= 1e-11 * scale)
    assert np.allclose(X_end, np.asarray(Xr), rtol=0, atol=1e-11)


def test_a_lane_does_not_depend_on_its_neighbours():
    """A cell swum alone, or at another place among other cells, gives the same bits (the sweep
    swims on only its pending cells)."""
    spec = SweepSpec()
    system = build_fish(spec.model, spec.family, mode="torque").system
    W = sweep_params(spec, np.array([0.9, 2.1]), np.array([0.8, 1.3, 2.2]))
    P = np.stack([system.params(w) for w in W], axis=1)
    X = np.asarray(system.functions["initial"].map(6)(np.zeros((system.n_base, 6)), P))
    lanes = build_lane_swim(system, 1.0, 0.01, 0.1, "rosw")
    Y, X_end = lanes(X, P)
    for cells in ([4], [5, 0], [3, 1, 2]):
        Yc, Xc = lanes(X[:, cells], P[:, cells])
        assert np.array_equal(Yc, Y[cells]) and np.array_equal(Xc, X_end[:, cells])


def test_a_lane_rollout_pickles_as_its_library():
    """Another process gets the same compiled kernel (the library is loaded, nothing rebuilt)."""
    import pickle

    spec = SweepSpec()
    system = build_fish(spec.model, spec.family, mode="torque").system
    W = sweep_params(spec, np.array([1.4]), np.array([0.9, 1.7]))
    P = np.stack([system.params(w) for w in W], axis=1)
    X = np.asarray(system.functions["initial"].map(2)(np.zeros((system.n_base, 2)), P))
    lanes = build_lane_swim(system, 1.0, 0.01, 0.1, "rosw")
    again = pickle.loads(pickle.dumps(lanes))
    assert again.library == lanes.library and len(pickle.dumps(lanes)) < 1000
    assert all(np.array_equal(a, b) for a, b in zip(again(X, P), lanes(X, P), strict=True))


def test_a_call_of_other_shapes_or_no_lane_names_them():
    """x0 and p of other shapes, or m = 0 lanes: a SimulationError naming x0 / p, not a build error."""
    from symfish.infra.errors import CompileError, SimulationError

    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 1)
    init = ca.Function("init", [x, p], [x * p])
    same = ca.Function("same", [x, p], [x])
    lanes = LaneRollout(init, same, same, "shape_test", 1, 2, 2)
    assert np.array_equal(lanes(np.ones((2, 3)), np.full((1, 3), 2.0))[1], np.full((2, 3), 2.0))
    for x0, pp, bad in (
        (np.zeros((2, 2)), np.zeros((1, 3)), {"p"}),
        (np.zeros((3, 2)), np.zeros((1, 2)), {"x0"}),
        (np.zeros((2, 0)), np.zeros((1, 0)), {"x0", "p"}),
    ):
        with pytest.raises(SimulationError) as e:
            lanes(x0, pp)
        assert not isinstance(e.value, CompileError)
        assert {b.field for b in e.value.problems} == bad
        assert all("m ≥ 1" in b.allowed for b in e.value.problems)


@pytest.mark.parametrize("cc", ["gcc -D__clang__", "clang"])
def test_the_kernel_is_refused_by_a_compiler_other_than_gcc(cc, monkeypatch):
    """clang would build it without vectorising it: the build stops at the ``#error`` (so the
    sweep takes the scalar swim). Under gcc the same source builds."""
    import shutil

    from symfish.compile.cache import build_library
    from symfish.compile.lanes import LANES_FLAGS
    from symfish.infra.errors import CompileError

    compiler, *define = cc.split()
    if shutil.which(compiler) is None:
        pytest.skip(f"{compiler} is not installed")
    x, p = ca.SX.sym("x", 1), ca.SX.sym("p", 0)
    f = ca.Function("f", [x, p], [ca.sin(x)])
    source = rollout_source(f, f, f, "symfish_lanes_cc_test", 1, 1, 1)
    monkeypatch.setenv("CC", compiler)
    with pytest.raises(CompileError, match="need GCC"):
        build_library(source, "lanes_cc_test", (*LANES_FLAGS, *define))
    monkeypatch.setenv("CC", "gcc")
    assert build_library(source, "lanes_cc_test", LANES_FLAGS).is_file()
