"""symfish.compile.rebuild: an SX Function evaluated again instruction by instruction through a rule."""

from __future__ import annotations

import casadi as ca
import numpy as np

from symfish.compile.rebuild import rebuild


def _function() -> ca.Function:
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p")
    y = ca.vertcat(ca.sin(x[0]) * p + ca.cos(x[1]), ca.atan2(x[2], 2.0), ca.fmax(x[0], x[1]) / (1 + x[2] ** 2))
    return ca.Function("f", [x, p], [y, ca.sqrt(x[0] ** 2 + p)], ["x", "p"], ["y", "r"])


def test_the_rule_that_keeps_every_value_gives_the_function_back_bit_for_bit():
    f = _function()
    args, outs = rebuild(f, lambda ins, value, work: value)
    g = ca.Function("g", args, outs)
    assert g.n_instructions() == f.n_instructions()
    rng = np.random.default_rng(0)
    for _ in range(5):
        x, p = rng.normal(size=3), rng.uniform(0.1, 2.0)
        for a, b in zip(f(x, p), g(x, p), strict=True):
            assert np.array_equal(np.asarray(a), np.asarray(b))


def test_a_rule_replaces_an_instruction_and_sees_the_slots_it_reads():
    f = _function()
    seen = []

    def rule(ins, value, work):  # noqa: ANN001, ANN202
        if ins.op == ca.OP_SIN:
            seen.append(ins)
            return ca.cos(work[ins.inputs[0]])  # sin(x0) read from its slot, taken as cos(x0)
        return value

    args, outs = rebuild(f, rule)
    g = ca.Function("g", args, outs)
    x, p = np.array([0.3, -0.7, 1.1]), 0.5
    assert len(seen) == 1 and seen[0].slot >= 0
    y = np.asarray(g(x, p)[0]).ravel()
    assert abs(y[0] - (np.cos(0.3) * 0.5 + np.cos(-0.7))) <= 1e-15
    assert np.array_equal(y[1:], np.asarray(f(x, p)[0]).ravel()[1:])


def test_the_input_symbols_keep_their_names_and_shapes():
    f = _function()
    args, outs = rebuild(f, lambda ins, value, work: value)
    assert [str(a) for a in (args[0][0], args[1])] == ["x_0", "p"]
    assert [a.shape for a in args] == [(3, 1), (1, 1)] and [o.shape for o in outs] == [(3, 1), (1, 1)]


def test_a_function_that_calls_another_is_not_rebuilt():
    """A call kept as a call (``never_inline``) reads one slot like a unary operation: taken as one,
    the rebuilt function would lose the call's result."""
    x = ca.SX.sym("x")
    inner = ca.Function("inner", [x], [ca.sin(x) * 2], {"never_inline": True})
    outer = ca.Function("outer", [x], [inner(x) + 1])
    assert any(outer.instruction_id(k) == ca.OP_CALL for k in range(outer.n_instructions()))
    assert rebuild(outer, lambda ins, value, work: value) is None
