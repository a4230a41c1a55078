"""A library built from several translation units: compiled side by side, linked into one, cached.

The optimiser's NLP is several units (``symfish.optimize.nlpcode.nlp_source``: the glue, then one
per swim kernel): each function of every unit must be callable from the one library, a unit's own
flags reach that unit only, and a unit that does not compile is a CompileError naming the library,
with the compiler's message.
"""

from __future__ import annotations

import ctypes

import casadi as ca
import numpy as np
import pytest

from symfish.compile.cache import build_library, load_external
from symfish.infra.errors import CompileError


def _functions() -> tuple[ca.Function, ca.Function]:
    x = ca.SX.sym("x", 2)
    return ca.Function("unit_a", [x], [ca.sin(x) * 3]), ca.Function("unit_b", [x], [ca.dot(x, x)])


def _unit(fn: ca.Function, name: str) -> str:
    """C of ``fn`` under its own generator name (CasADi prefixes a unit's exported helpers with it)."""
    cg = ca.CodeGenerator(name, {"with_header": False})
    cg.add(fn)
    return cg.dump()


def test_two_units_link_into_one_library_and_are_built_once(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    a, b = _functions()
    units = [_unit(a, "unit_0"), _unit(b, "unit_1")]  # each unit has its own static helpers
    library = build_library(units, "two_units", ("-O1", "-fPIC", "-shared"))
    loaded = load_external(["unit_a", "unit_b"], library)
    x = np.array([0.3, -1.2])
    np.testing.assert_allclose(np.asarray(loaded["unit_a"](x)).ravel(), 3 * np.sin(x), rtol=1e-15)
    assert float(loaded["unit_b"](x)) == pytest.approx(float(x @ x), rel=1e-15)
    stamp = library.stat().st_mtime_ns
    assert build_library(units, "two_units", ("-O1", "-fPIC", "-shared")) == library  # from the cache
    assert library.stat().st_mtime_ns == stamp
    assert build_library(units[::-1], "two_units", ("-O1", "-fPIC", "-shared")) != library  # other sources


def test_a_unit_that_does_not_compile_is_a_compile_error(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    a, _ = _functions()
    with pytest.raises(CompileError, match="two_units.*error"):
        build_library([_unit(a, "unit_0"), "int broken( {"], "two_units", ("-O1", "-fPIC", "-shared"))
    assert not list(tmp_path.glob("two_units-*.so"))  # nothing half-built is left in the cache


def test_unit_flags_reach_their_own_unit_only_and_name_another_library(tmp_path, monkeypatch):
    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    a, b = _functions()
    macro = "#ifndef SCALE\n#define SCALE 1\n#endif\ndouble unit_scale(void) { return SCALE; }\n"
    units = [_unit(a, "unit_0") + macro, _unit(b, "unit_1") + macro.replace("unit_scale", "unit_scale_b")]
    flags = ("-O1", "-fPIC", "-shared")
    plain = build_library(units, "two_units", flags)
    scaled = build_library(units, "two_units", flags, unit_flags=[("-DSCALE=3",), ()])
    assert scaled != plain
    lib = ctypes.CDLL(str(scaled))
    for name, want in (("unit_scale", 3.0), ("unit_scale_b", 1.0)):
        getattr(lib, name).restype = ctypes.c_double
        assert getattr(lib, name)() == want
    with pytest.raises(CompileError, match="2 units"):
        build_library(units, "two_units", flags, unit_flags=[()])


def test_the_key_names_the_compiler_binary_and_for_native_flags_the_cpu(tmp_path, monkeypatch):
    """A library built for one CPU or by one compiler is not reused by another (its code may not run there)."""
    from symfish.compile import cache

    monkeypatch.setenv("SYMFISH_CACHE", str(tmp_path))
    a, _ = _functions()
    unit = _unit(a, "unit_0")
    portable, native = ("-O1", "-fPIC", "-shared"), ("-O1", "-march=native", "-fPIC", "-shared")
    first = {flags: build_library(unit, "keyed", flags) for flags in (portable, native)}
    assert cache._host_cpu()  # this machine's CPU is described, whatever the platform
    monkeypatch.setattr(cache, "_host_cpu", lambda: "another cpu")
    assert build_library(unit, "keyed", portable) == first[portable]  # no native flag: the CPU does not matter
    assert build_library(unit, "keyed", native) != first[native]
    monkeypatch.setattr(cache, "_toolchain", lambda cc: "an upgraded compiler")
    assert build_library(unit, "keyed", portable) != first[portable]


def test_a_field_of_the_host_cpu_is_read_from_its_description(monkeypatch):
    from symfish.compile import cache

    monkeypatch.setattr(cache, "_host_cpu", lambda: "flags=fpu avx2\nvendor_id=AuthenticAMD")
    assert cache.host_cpu_field("vendor_id") == "AuthenticAMD"
    assert cache.host_cpu_field("flags") == "fpu avx2"
    assert cache.host_cpu_field("model name") == ""  # not described


def test_manifests_that_load_a_library_without_building_name_the_toolchain_too(monkeypatch):
    """The compiled dynamics' and the replays' manifests (read before any build) change with the CPU
    (their flags say native, or not) and with the compiler, so neither loads another machine's library."""
    from symfish.compile import build, cache
    from symfish.identify import replay
    from symfish.model import load_model

    model = load_model("paper_fish")

    def names() -> tuple[str, str]:
        return build._jit_stem(model, True), replay._manifest(model, 60.0, 4, 2).name

    jit, rep = names()
    monkeypatch.setattr(cache, "_host_cpu", lambda: "another cpu")
    assert names()[0] != jit  # -march=native
    assert names()[1] == rep  # the replay's flags are portable: the CPU does not matter
    monkeypatch.setattr(cache, "_toolchain", lambda cc: "an upgraded compiler")
    assert names()[1] != rep
