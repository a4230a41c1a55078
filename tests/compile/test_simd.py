"""The SIMD batched kernel against CasADi's own evaluation, its layouts and its fallback.

Accuracy is ``max|batched − casadi| / max|casadi|`` per output over random
states (q uniform in ±π, q̇, q̈, τ standard normal), ≤ 1e-12: the kernel is
IEEE arithmetic in CasADi's order (no -ffast-math) with libmvec sin/cos (see symfish.compile.simd).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.batch import BatchedFunction
from symfish.compile.build import build_dynamics
from symfish.compile.cache import host_cpu_field
from symfish.compile.rnea import build_rnea
from symfish.compile.simd import UnsupportedOperation, libm_prototypes, simd_flags, simd_source, vector_width
from symfish.infra.errors import CompileError
from symfish.model import bundled_models, load_model

RTOL = 1e-12
N = 301  # not a multiple of the block size or the vector width


def _inputs(f: ca.Function, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(f.n_in()):
        scale = np.pi if f.name_in(i) == "q" else 1.0
        out.append(rng.uniform(-scale, scale, (n, f.nnz_in(i))) if scale != 1.0 else rng.normal(size=(n, f.nnz_in(i))))
    return out


def _reference(f: ca.Function, ins: list[np.ndarray]) -> list[np.ndarray]:
    """CasADi's evaluation (nonzeros of every output), one state per row."""
    rows = [[] for _ in range(f.n_out())]
    for k in range(len(ins[0])):
        res = f.call([ca.DM(a[k]) for a in ins])
        for j, r in enumerate(res):
            rows[j].append(np.array(ca.DM(r).nonzeros()))
    return [np.array(r).reshape(len(ins[0]), -1) for r in rows]


def _worst(ours: list[np.ndarray], ref: list[np.ndarray]) -> float:
    return max(float(np.max(np.abs(o - r)) / np.max(np.abs(r))) for o, r in zip(ours, ref, strict=True))


@pytest.mark.parametrize("name", bundled_models())
@pytest.mark.parametrize(
    "function", ["mass_matrix", "inverse_dynamics", "bias", "coriolis_matrix", "forward_dynamics", "jacobians"]
)
def test_simd_matches_casadi(name: str, function: str) -> None:
    model = load_model(name)
    f = build_dynamics(model).functions[function]
    batch = BatchedFunction(f, threads=2, simd=True)
    assert batch.kernel == "simd", batch.fallback_reason
    ins = _inputs(f, N, seed=5)
    if function == "forward_dynamics" and model.base == "6dof":
        # D is singular at the Z-Y-X Euler pitch ±π/2, where q̈ is undefined: keep |θ| ≤ 0.4 π
        ins[0][:, 4] *= 0.4
    assert _worst(batch(*ins), _reference(f, ins)) <= RTOL


@pytest.mark.parametrize("threads", [1, 2])
def test_columns_layout_equals_rows_layout(threads: int) -> None:
    model = load_model("paper_fish")
    f = build_rnea(model, water=False)
    rows = BatchedFunction(f, threads=threads)
    cols = BatchedFunction(f, threads=threads, layout="columns")
    ins = _inputs(f, 1000, seed=6)
    (by_rows,) = rows(*ins)
    (by_cols,) = cols(*[np.ascontiguousarray(a.T) for a in ins])
    assert by_cols.shape == (model.n_q, 1000)
    np.testing.assert_array_equal(by_cols.T, by_rows)
    assert _worst([by_rows[:50]], _reference(f, [a[:50] for a in ins])) <= RTOL


def test_unsupported_operation_falls_back_to_scalar_loop() -> None:
    x = ca.SX.sym("x", 2)
    f = ca.Function("has_eq", [x], [ca.vertcat(x[0] == x[1], ca.sin(x[0]))], ["x"], ["y"])
    with pytest.raises(UnsupportedOperation):
        simd_source(f, "kernel")
    batch = BatchedFunction(f, threads=2, simd=True)
    assert batch.kernel == "scalar" and "operation" in batch.fallback_reason
    ins = [np.array([[1.0, 1.0], [0.5, 2.0]] * 40)]
    (y,) = batch(*ins)
    np.testing.assert_array_equal(y, _reference(f, ins)[0])
    (y_cols,) = BatchedFunction(f, threads=1, layout="columns")(np.ascontiguousarray(ins[0].T))
    np.testing.assert_array_equal(y_cols.T, y)


def test_mx_function_is_expanded() -> None:
    x = ca.MX.sym("x", 3)
    f = ca.Function("mx_fn", [x], [ca.sin(x) * ca.cos(x[0]) + x**2])
    batch = BatchedFunction(f, threads=1)
    assert batch.kernel == "simd"
    ins = _inputs(f, 40, seed=1)
    assert _worst(batch(*ins), _reference(f, ins)) <= RTOL


def test_structural_zeros_are_written() -> None:
    """A sparse output with nonzeros no instruction computes still gets every entry."""
    x = ca.SX.sym("x", 2)
    out = ca.SX(3, 1)
    out[0], out[2] = ca.sin(x[0]), 0  # entry 2 a structural nonzero holding 0
    f = ca.Function("sparse_out", [x], [out])
    batch = BatchedFunction(f, threads=1)
    ins = _inputs(f, 20, seed=2)
    got = batch(*ins, out=[np.full((20, f.nnz_out(0)), np.nan)])
    np.testing.assert_allclose(got[0], _reference(f, ins)[0], rtol=RTOL, atol=0)


def test_the_prototypes_name_each_called_function_once_and_mark_only_the_vector_ones() -> None:
    """The kernels' and the lanes' C heads: a call inside a longer name (``asin(``) declares no
    ``sin``; a function outside ``vector`` gets a plain prototype; none for a name never called."""
    text = "w0 = asin(x); w1 = pow(w0, y); w2 = atan2(w1, w0); w3 = asin(w2);"
    assert libm_prototypes(text, vector={"pow", "sin"}) == (
        "double asin(double);\n"
        "double atan2(double, double);\n"
        "#pragma omp declare simd notinbranch\ndouble pow(double, double);\n"
    )
    assert libm_prototypes("w0 = x * y;", vector={"sin"}) == ""


def test_bad_layout_and_output_are_clear_errors() -> None:
    f = build_rnea(load_model("paper_fish"))
    with pytest.raises(CompileError, match="layout"):
        BatchedFunction(f, layout="diagonal")
    batch = BatchedFunction(f, threads=1)
    ins = _inputs(f, 10, seed=3)
    with pytest.raises(CompileError, match="output 0"):
        batch(*ins, out=[np.empty((10, f.nnz_out(0)), order="F")[:, :2]])


def test_loading_a_kernel_keeps_subnormals() -> None:
    """No flush-to-zero side effect on the process (as a -ffast-math library would have)."""
    x = ca.SX.sym("x", 2)
    batch = BatchedFunction(ca.Function("tiny", [x], [x * 0.25]), threads=1)
    assert batch.kernel == "simd"
    tiny = np.array([[2.2250738585072014e-308, 1e-310]])
    (y,) = batch(tiny)
    np.testing.assert_array_equal(y, tiny * 0.25)
    assert float(np.float64(2.2250738585072014e-308) / 4.0) > 0.0


def test_compile_failure_falls_back_to_scalar_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    import symfish.compile.batch as batch_module

    monkeypatch.setattr(batch_module, "simd_flags", lambda: ("-fno-such-flag-for-symfish", "-shared"))
    f = build_rnea(load_model("paper_fish"))
    batch = BatchedFunction(f, threads=1)
    assert batch.kernel == "scalar" and "failed" in batch.fallback_reason
    ins = _inputs(f, 30, seed=4)
    np.testing.assert_allclose(batch(*ins)[0], _reference(f, ins)[0], rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("layout", ["rows", "columns"])
def test_threads_split_the_states(monkeypatch: pytest.MonkeyPatch, layout: str) -> None:
    """The scalar kernel with threads=3: every chunk (one in the caller, two on the pool) lands where it belongs."""
    import symfish.compile.batch as batch_module

    monkeypatch.setattr(batch_module, "MIN_WORK_PER_THREAD", 1)  # split even these few states
    f = build_rnea(load_model("paper_fish"), water=False)
    batch = BatchedFunction(f, threads=3, simd=False, layout=layout)
    assert batch.kernel == "scalar"
    submitted = []
    submit = batch._pool.submit
    monkeypatch.setattr(batch._pool, "submit", lambda fn, *a: submitted.append(a[2:]) or submit(fn, *a))
    ins = _inputs(f, N, seed=7)
    args = ins if layout == "rows" else [np.ascontiguousarray(a.T) for a in ins]
    (tau,) = batch(*args)
    rows = tau if layout == "rows" else tau.T
    # chunks 1 and 2 of [0, 100), [100, 200), [200, 301) by their state counts
    assert submitted == [(100,), (101,)]
    assert _worst([rows], _reference(f, ins)) <= RTOL


@pytest.mark.parametrize("layout", ["rows", "columns"])
def test_simd_threads_take_chunks_and_change_nothing(monkeypatch: pytest.MonkeyPatch, layout: str) -> None:
    """The SIMD kernel on 3 threads (C threads taking CHUNK states at a time): the 1-thread result bit for bit."""
    import symfish.compile.batch as batch_module
    from symfish.compile.threads import CHUNK

    monkeypatch.setattr(batch_module, "MIN_WORK_PER_THREAD", 1)  # split even these few states
    f = build_rnea(load_model("paper_fish"), water=False)
    n = 3 * CHUNK + N  # four chunks, the last one short and not a multiple of the vector width
    ins = _inputs(f, n, seed=7)
    args = ins if layout == "rows" else [np.ascontiguousarray(a.T) for a in ins]
    one, three = BatchedFunction(f, threads=1, layout=layout), BatchedFunction(f, threads=3, layout=layout)
    assert one.kernel == three.kernel == "simd"
    calls = []
    threaded = three._threaded
    monkeypatch.setattr(three, "_threaded", lambda i, o, *a: calls.append(a) or threaded(i, o, *a))
    (tau,) = three(*args)
    assert calls == [(n, 3)]
    np.testing.assert_array_equal(tau, one(*args)[0])
    rows = tau if layout == "rows" else tau.T
    assert _worst([rows[::7]], _reference(f, [a[::7] for a in ins])) <= RTOL


def test_under_one_allowed_core_a_call_starts_no_thread() -> None:
    """``symbol_workers``: a call asking for 3 threads runs on the caller alone when its affinity allows
    one core (a thread there would only take turns with it), on 3 otherwise; the result is the same."""
    import ctypes
    import os

    f = build_rnea(load_model("paper_fish"), water=False)
    batch = BatchedFunction(f, threads=3)
    assert batch.kernel == "simd"
    workers = getattr(ctypes.CDLL(str(batch.library)), f"symfish_simd_{f.name()}_workers")
    workers.restype, workers.argtypes = ctypes.c_long, [ctypes.c_long]
    ins = _inputs(f, 2 * 1024 + 5, seed=3)
    allowed = os.sched_getaffinity(0)
    try:
        os.sched_setaffinity(0, {min(allowed)})  # this thread only: the C reads the caller's own mask
        alone, (tau_alone,) = workers(3), batch(*ins)
    finally:
        os.sched_setaffinity(0, allowed)
    assert alone == 1 and workers(1) == 1
    assert workers(3) == (3 if len(allowed) > 1 else 1)
    np.testing.assert_array_equal(tau_alone, batch(*ins)[0])


def test_the_vector_width_is_512_bits_only_on_amd_cpus_with_avx512() -> None:
    """8 states per instruction where measured faster (an AMD CPU with AVX-512F), 4 elsewhere: on
    Intel's AVX-512 CPUs, on AVX2-only ones and where the CPU is not described."""
    amd, intel = "AuthenticAMD", "GenuineIntel"
    assert vector_width(amd, "fpu sse2 avx2 avx512f avx512dq") == 512
    assert vector_width(amd, "fpu sse2 avx2 fma") == 256
    assert vector_width(amd, "fpu avx512fp16") == 256  # a flag that only starts with avx512f
    assert vector_width(intel, "fpu sse2 avx2 avx512f avx512dq") == 256
    assert vector_width("", "") == 256
    host = vector_width(host_cpu_field("vendor_id"), host_cpu_field("flags"))
    assert [f for f in simd_flags() if f.startswith("-mprefer-vector-width=")] == [f"-mprefer-vector-width={host}"]
