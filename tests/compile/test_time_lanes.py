"""A function of time at a block of times in one SIMD call (``symfish.compile.time_lanes``).

The compiled Function must equal the SX function at every time of every group to rounding
(libmvec's sin/cos/atan2 are within 4 ulp), with the operations a swim's time terms hold (the
joint wave's trigonometry, the chord fit's atan2 and square roots, a saturation's fmin/fmax);
its symbol is named by its code, so two functions never share one; its object file links into
another library (``build_library(objects=)``), which then calls it; and it needs GCC: under
another compiler it is a CompileError (the swims then keep their scalar terms).
"""

from __future__ import annotations

import shutil

import casadi as ca
import numpy as np
import pytest

from symfish.compile.cache import build_library, build_object, generate_c, load_external
from symfish.compile.time_lanes import PAD, time_lanes, time_lanes_source
from symfish.infra.errors import CompileError

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="the lanes build with GCC")


def _terms() -> ca.Function:
    """A time function with a swim's operations: T(t, p) (4 entries, one a structural zero)."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 3)
    phase = 2 * np.pi * p[0] * t + p[1]
    aim = ca.atan2(p[2] * ca.sin(phase), 1 + 0.5 * ca.cos(phase))
    T = ca.vertcat(aim, ca.sqrt(1 + ca.sin(phase) ** 2) / (2 + ca.cos(aim)), ca.fmin(ca.fmax(phase, -1), 1.5))
    T = ca.vertcat(T[:2], ca.SX(1, 1), T[2])  # an entry no instruction writes
    return ca.Function("terms", [t, p], [T], ["t", "p"], ["T"])


def _expected(f: ca.Function, t0: float, p: np.ndarray, offsets: list[float]) -> np.ndarray:
    return np.hstack([np.asarray(f(t0 + o, p)) for o in offsets])


@pytest.mark.parametrize("groups", [([0.5e-3, 1.5e-3, 2.5e-3], [1e-3, 2e-3, 3e-3]), ([0.01 * j for j in range(19)],)])
def test_each_group_is_the_function_at_its_times_to_rounding(tmp_path, monkeypatch, groups):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    f, p = _terms(), np.array([1.1, 0.3, 0.8])
    lanes = time_lanes(f, groups, "test_lanes")
    assert lanes.function.n_out() == len(groups)
    for t0 in (0.0, 0.37, 12.5):
        out = lanes.function(t0, p)
        out = out if isinstance(out, (list, tuple)) else [out]
        for got, offsets in zip(out, groups, strict=True):
            want = _expected(f, t0, p, offsets)
            assert np.asarray(got).shape == want.shape
            np.testing.assert_allclose(np.asarray(got), want, rtol=1e-13, atol=1e-13)  # libmvec: a few ulp
            assert np.all(np.asarray(got)[2] == 0.0)  # the structural zero is written, not left as it was


def test_lanes_are_padded_and_the_symbol_is_named_by_the_code(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    f = _terms()
    source = time_lanes_source(f, [[0.1 * j for j in range(11)]], "draft")
    assert f"OFF[{2 * PAD}]" in source  # 11 times → two vectors of PAD lanes
    one = time_lanes(f, [[0.1, 0.2]], "test_lanes")
    again = time_lanes(f, [[0.1, 0.2]], "test_lanes")
    other = time_lanes(f, [[0.1, 0.3]], "test_lanes")
    assert one.function.name() == again.function.name() != other.function.name()
    assert one.object == again.object != other.object


def test_a_library_that_links_its_object_calls_it(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    f, p = _terms(), np.array([0.9, -0.2, 1.3])
    lanes = time_lanes(f, [[0.0, 0.25, 0.5]], "test_lanes")
    t0, pm = ca.MX.sym("t0"), ca.MX.sym("p", 3)
    caller = ca.Function("caller", [t0, pm], [2 * lanes.function(t0, pm)])
    library = build_library(generate_c([caller]), "caller", ("-O1", "-fPIC", "-shared"), objects=[lanes.object])
    got = np.asarray(load_external(["caller"], library)["caller"](0.8, p))
    np.testing.assert_allclose(got, 2 * _expected(f, 0.8, p, [0.0, 0.25, 0.5]), rtol=1e-13, atol=1e-13)
    assert build_library(generate_c([caller]), "caller", ("-O1", "-fPIC", "-shared")) != library  # objects key it


def test_another_compiler_is_a_compile_error(tmp_path, monkeypatch):
    if shutil.which("clang") is None:
        pytest.skip("no second compiler")
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "clang")
    with pytest.raises(CompileError, match="need GCC"):
        time_lanes(_terms(), [[0.0, 0.1]], "test_lanes")
    assert not list(tmp_path.glob("test_lanes-*"))  # nothing half-built is left in the cache


def test_an_object_is_built_once_and_named_by_its_source(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    obj = build_object("double unit_value(void) { return 3.0; }\n", "unit", ("-O1", "-fPIC", "-shared"))
    stamp = obj.stat().st_mtime_ns
    assert build_object("double unit_value(void) { return 3.0; }\n", "unit", ("-O1", "-fPIC", "-shared")) == obj
    assert obj.stat().st_mtime_ns == stamp
    assert build_object("double unit_value(void) { return 4.0; }\n", "unit", ("-O1", "-fPIC", "-shared")) != obj
    with pytest.raises(CompileError, match="unit"):
        build_object("double broken( {", "unit", ("-O1", "-fPIC"))
