"""CasADi's generated C with each SX function's inputs read through one pointer (``direct_inputs``).

CasADi tests an input pointer again at every entry it reads (``arg[i]? arg[i][j] : 0``); the swims'
C reads each input through one pointer chosen at the function's start (a zero array where the input
is null). The rewrite must leave no per-entry test, keep every value (a null input still reads as
zeros) and touch nothing else.
"""

from __future__ import annotations

import ctypes
import re

import casadi as ca
import numpy as np

from symfish.compile.cache import build_library, direct_inputs, generate_c
from symfish.swim.step import kept_as_call

#: no contraction into fused multiply-adds, so both builds round alike whatever their blocks
FLAGS = ("-O2", "-ffp-contract=off", "-fPIC", "-shared")


def _function() -> ca.Function:
    """An SX function of two inputs that calls another SX function kept as a call twice (as a swim's
    step does): once on its own inputs, which CasADi passes on as pointers (a null input reaches
    the callee null), once on computed ones."""
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    inner = kept_as_call(ca.Function("inner", [x, y], [ca.vertcat(x[0] * y[1] + ca.sin(x[2]), y[0] - x[1] / 3)]))
    z = inner(x, y) + inner(x * 2, y + 1)
    return ca.Function("outer", [x, y], [ca.vertcat(z, x[2] * y[0]), ca.dot(x, x)], ["x", "y"], ["z", "n"])


def _undone(rewritten: str) -> str:
    """CasADi's text back from :func:`direct_inputs`' (its lines out, its reads as they were)."""
    kept = [
        line
        for line in rewritten.splitlines(keepends=True)
        if not line.startswith(("  static const casadi_real sf_zeros", "  const casadi_real* sf_in"))
    ]
    return re.sub(r"sf_in(\d+)\[(\d+)\]", r"arg[\1]? arg[\1][\2] : 0", "".join(kept))


def _call(library, name: str, inputs: list[np.ndarray | None], f: ca.Function) -> list[np.ndarray]:
    """``name(arg, res, iw, w, 0)`` from the library through ctypes; None: a null input pointer."""
    fn = getattr(ctypes.CDLL(str(library)), name)
    fn.restype = ctypes.c_int
    arrays = [None if a is None else np.ascontiguousarray(a, dtype=float) for a in inputs]
    outs = [np.full(f.nnz_out(i), np.nan) for i in range(f.n_out())]
    arg = (ctypes.c_void_p * max(1, f.sz_arg()))(*[None if a is None else a.ctypes.data for a in arrays])
    res = (ctypes.c_void_p * max(1, f.sz_res()))(*[o.ctypes.data for o in outs])
    iw = (ctypes.c_longlong * max(1, f.sz_iw()))()
    w = (ctypes.c_double * max(1, f.sz_w()))()
    assert fn(arg, res, iw, w, 0) == 0
    return outs


def test_no_entry_is_read_through_a_test_of_its_pointer_and_nothing_else_changes():
    f = _function()
    sx = generate_c([f])
    both = generate_c([f, f.map(3)])  # with an MX function (the map), which reads and passes on its own way
    for source in (sx, both):
        assert re.search(r"arg\[\d+\]\? arg\[\d+\]\[\d+\] : 0", source)  # CasADi's form, which the rewrite targets
        assert re.search(r"arg\[\d+\] = arg\[\d+\]\? arg\[\d+\] \+ \d+ : 0", source)  # a pointer passed on
        rewritten = direct_inputs(source)
        assert not re.search(r"arg\[\d+\]\? arg\[\d+\]\[\d+\] : 0", rewritten)
        assert re.search(r"const casadi_real\* sf_in1 = arg\[1\] \? arg\[1\] : sf_zeros;", rewritten)
        assert _undone(rewritten) == source  # every other line as CasADi wrote it
        assert direct_inputs(rewritten) == rewritten  # nothing left to rewrite
    assert direct_inputs("int answer(void) { return 42; }\n") == "int answer(void) { return 42; }\n"


def test_the_rewritten_library_gives_the_same_values_and_reads_a_null_input_as_zeros(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    f = _function()
    source = generate_c([f])
    before = build_library(source, "direct_before", FLAGS)
    after = build_library(direct_inputs(source), "direct_after", FLAGS)
    rng = np.random.default_rng(5)
    for _ in range(20):
        x, y = rng.normal(size=3), rng.normal(size=2)
        expected = [np.asarray(v).ravel() for v in f(x, y)]
        for library in (before, after):
            got = _call(library, "outer", [x, y], f)
            assert all(np.array_equal(g, e) for g, e in zip(got, expected, strict=True))
    x = rng.normal(size=3)
    zero_y = [np.asarray(v).ravel() for v in f(x, np.zeros(2))]
    for library in (before, after):
        got = _call(library, "outer", [x, None], f)
        assert all(np.array_equal(g, e) for g, e in zip(got, zero_y, strict=True))
