"""C of an SX function as one loop over states, vectorised across states (SIMD).

:func:`simd_source` walks a CasADi SX function's instruction list
(``instruction_id`` / ``_input`` / ``_output`` / ``_constant``) and emits it as
the body of a single ``for`` loop over states: every instruction's result becomes
a local ``double`` (the calls — sin, cos, … — and what they need first, see
``_body``), so under ``#pragma omp simd`` GCC evaluates 4 (AVX2) or 8
(AVX-512) states per instruction, and sin/cos/exp/log become glibc libmvec's
SIMD versions. Two memory layouts:

* ``"rows"`` — (N, nnz) in C order, one state per row (entry ``i`` of state
  ``k`` at ``k·nnz + i``): the layout of :class:`~symfish.compile.batch.BatchedFunction`.
  The kernel transposes blocks of :data:`BLOCK` states into stack buffers
  (L1-resident) before and after the vectorised loop, so no NumPy transpose
  is needed;
* ``"columns"`` — (nnz, N) in C order, one state per column (``i·N + k``):
  contiguous across states, no transposition at all.

Accuracy: arithmetic is IEEE double in CasADi's order (no ``-ffast-math``);
only sin, cos, exp, log and pow are libmvec's SIMD versions (≤ 4 ulp instead
of libm's < 1 ulp), declared ``omp declare simd`` here. Against CasADi's own
evaluation the results agree to ≲ 1e-14 relative (``max|Δ| / max|ref|`` per
output) on the bundled models; ``tests/compile/test_simd.py`` checks ≤ 1e-12.

``-ffast-math`` would do the same job (glibc declares the SIMD versions only
under ``__FAST_MATH__``) at the same measured speed and also ≲ 1e-14 relative
(≤ 8e-15 measured, ``forward_dynamics`` of fish_4link, where reassociation
adds to the libmvec error), but GCC 12 then links ``crtfastmath.o`` into the
shared library, whose constructor switches the *whole process* to
flush-denormals-to-zero when ctypes loads it (hypothesis, for one, then
refuses to run) — so it is not used.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Collection

import casadi as ca

from symfish.compile.cache import host_cpu_field
from symfish.compile.threads import driver_source

__all__ = [
    "simd_source",
    "as_sx",
    "vector_width",
    "simd_flags",
    "libm_prototypes",
    "LIBM_ARITY",
    "BLOCK",
    "UnsupportedOperation",
]


def vector_width(vendor: str, flags: str) -> int:
    """The SIMD kernels' preferred vector width (bits) on a CPU of ``vendor`` (``/proc/cpuinfo``'s
    ``vendor_id``) with feature ``flags``: 512 on an AMD CPU with AVX-512F (Zen 4 executes 512-bit
    instructions without lowering its clock), else 256."""
    return 512 if vendor == "AuthenticAMD" and "avx512f" in flags.split() else 256


@functools.cache
def simd_flags() -> tuple[str, ...]:
    """Compiler flags of the SIMD kernels on this host (its CPU read once, at the first call).

    ``-fopenmp-simd`` honours ``#pragma omp simd`` (no OpenMP runtime); ``-fno-math-errno`` lets
    sqrt vectorise; ``-fno-builtin-sin/cos`` stop GCC fusing a sin and a cos of one angle into
    ``sincos``, which has no SIMD form and blocks vectorisation; ``-z defs`` turns a missing
    libmvec symbol into a build error (→ scalar path); ``-mprefer-vector-width``
    (:func:`vector_width`): 256 gives 4 states per instruction (and libmvec's AVX2 sin/cos) where
    ``-march=native`` would tune for 128-bit vectors (GCC 12 calls the AMD EPYC VMs znver3, per
    ``gcc -march=native -Q --help=target``); 512 gives 8 (libmvec's AVX-512 ``_ZGVeN8v_sin``) on
    an AMD CPU with AVX-512F. On CPUs without AVX it changes nothing; Intel's AVX-512 CPUs keep
    256, the width GCC itself prefers there. The widths were chosen by measurement (the
    benchmarks page)."""
    width = vector_width(host_cpu_field("vendor_id"), host_cpu_field("flags"))
    return (
        "-O3",
        "-march=native",
        f"-mprefer-vector-width={width}",
        "-fno-math-errno",
        "-fopenmp-simd",
        "-pthread",
        "-fno-builtin-sin",
        "-fno-builtin-cos",
        "-fPIC",
        "-shared",
        "-Wl,-z,defs",
    )


#: libm functions with a SIMD version in glibc's libmvec (since glibc 2.22)
_VECTOR_MATH = ("sin", "cos", "exp", "log", "pow")

#: states per transposed block in the ``"rows"`` layout
BLOCK = 16

#: the rows kernel's transposition of a whole block with AVX (x86-64 with AVX; elsewhere loops):
#: entries j, j + 1 of 4 states (rows of w entries, 16-byte loads) to or from 4 states of each
#: entry in the block (32-byte stores or loads), the last pair of an odd w overlapping the one before
_TRANSPOSE = """#ifdef __AVX__
#include <immintrin.h>
static inline void sf_gather(double* restrict a, const double* restrict s, long w) {
  for (long i = 0; i < w; i += 2) {
    long j = i + 2 <= w ? i : w - 2;
    __m256d x = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s + j)), _mm_loadu_pd(s + 2 * w + j), 1);
    __m256d y = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s + w + j)), _mm_loadu_pd(s + 3 * w + j), 1);
    _mm256_store_pd(a + j * BLOCK, _mm256_unpacklo_pd(x, y));
    _mm256_store_pd(a + (j + 1) * BLOCK, _mm256_unpackhi_pd(x, y));
  }
}
static inline void sf_scatter(double* restrict d, const double* restrict r, long w) {
  for (long i = 0; i < w; i += 2) {
    long j = i + 2 <= w ? i : w - 2;
    __m256d e = _mm256_load_pd(r + j * BLOCK), f = _mm256_load_pd(r + (j + 1) * BLOCK);
    __m256d lo = _mm256_unpacklo_pd(e, f), hi = _mm256_unpackhi_pd(e, f);
    _mm_storeu_pd(d + j, _mm256_castpd256_pd128(lo));
    _mm_storeu_pd(d + w + j, _mm256_castpd256_pd128(hi));
    _mm_storeu_pd(d + 2 * w + j, _mm256_extractf128_pd(lo, 1));
    _mm_storeu_pd(d + 3 * w + j, _mm256_extractf128_pd(hi, 1));
  }
}
#endif
"""

#: the widest output (entries) :data:`_TRANSPOSE` scatters; a wider one, such as fish_4link's
#: Jacobians (3 × 72), keeps the loop, which measured faster there (the benchmarks page)
_SCATTER_MAX = 36

#: C of the elementwise operations without a branch or a comparison, shared with the lane kernels
#: (:mod:`symfish.compile.lanes`), which add their own branch-free selects
ARITHMETIC_UNARY = {
    ca.OP_NEG: "-{0}",
    ca.OP_SQ: "{0} * {0}",
    ca.OP_TWICE: "2.0 * {0}",
    ca.OP_INV: "1.0 / {0}",
    ca.OP_SQRT: "__builtin_sqrt({0})",
    ca.OP_SIN: "sin({0})",
    ca.OP_COS: "cos({0})",
    ca.OP_EXP: "exp({0})",
    ca.OP_LOG: "log({0})",
    ca.OP_FABS: "__builtin_fabs({0})",
    ca.OP_ASIN: "asin({0})",
    ca.OP_ACOS: "acos({0})",
    ca.OP_ATAN: "atan({0})",
    ca.OP_SINH: "sinh({0})",
    ca.OP_COSH: "cosh({0})",
    ca.OP_TANH: "tanh({0})",
    ca.OP_ERF: "erf({0})",
    ca.OP_FLOOR: "__builtin_floor({0})",
    ca.OP_CEIL: "__builtin_ceil({0})",
    ca.OP_ASSIGN: "{0}",
}
ARITHMETIC_BINARY = {
    ca.OP_ADD: "{0} + {1}",
    ca.OP_SUB: "{0} - {1}",
    ca.OP_MUL: "{0} * {1}",
    ca.OP_DIV: "{0} / {1}",
    ca.OP_POW: "pow({0}, {1})",
    ca.OP_CONSTPOW: "pow({0}, {1})",
    ca.OP_ATAN2: "atan2({0}, {1})",
}
_UNARY = {
    **ARITHMETIC_UNARY,
    ca.OP_TAN: "tan({0})",
    ca.OP_SIGN: "(({0}) > 0.0 ? 1.0 : (({0}) < 0.0 ? -1.0 : 0.0))",
}
_BINARY = {
    **ARITHMETIC_BINARY,
    ca.OP_FMIN: "__builtin_fmin({0}, {1})",
    ca.OP_FMAX: "__builtin_fmax({0}, {1})",
    ca.OP_FMOD: "fmod({0}, {1})",
}


class UnsupportedOperation(ValueError):
    """The function uses an operation :func:`simd_source` cannot emit (use the scalar loop)."""


def as_sx(f: ca.Function) -> ca.Function:
    """``f`` as an SX function (``expand`` of an MX function); raises UnsupportedOperation."""
    if f.is_a("SXFunction"):
        return f
    try:
        return f.expand()
    except RuntimeError as exc:
        raise UnsupportedOperation(f"{f.name()} cannot be expanded to SX: {exc}") from None


def _constant(value: float) -> str:
    if math.isnan(value):
        return '__builtin_nan("")'
    if math.isinf(value):
        return "__builtin_inf()" if value > 0 else "(-__builtin_inf())"
    return repr(float(value))


#: operations emitted as a call (libm or libmvec): a call clobbers every vector register
_CALLS = frozenset(
    (ca.OP_SIN, ca.OP_COS, ca.OP_TAN, ca.OP_EXP, ca.OP_LOG, ca.OP_ASIN, ca.OP_ACOS, ca.OP_ATAN, ca.OP_SINH)
    + (ca.OP_COSH, ca.OP_TANH, ca.OP_ERF, ca.OP_POW, ca.OP_CONSTPOW, ca.OP_ATAN2, ca.OP_FMOD)
)


def _body(f: ca.Function, load: str, store: str) -> list[str]:
    """The instruction list as C statements, one ``double v<k>`` per instruction (SSA).

    Order: first the calls (sin, cos, …) and the instructions they need, then the rest,
    each part in CasADi's order (a topological order: the first part is closed under
    dependencies). A call clobbers every vector register, so values live across it are
    spilled: CasADi's order puts the paper fish's sin/cos of q1 and q2 amid the RNEA's
    forward pass, with a dozen values live across them. The same arithmetic, bit for bit the
    same results (the measurement: the benchmarks page).
    """
    slot: dict[int, int] = {}  # work-vector slot -> the instruction whose value it holds
    lines, deps, written = [], [], set()
    for k in range(f.n_instructions()):
        op, arg, res = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            lines.append(f"double v{k} = " + load.format(a=arg[0], i=arg[1]) + ";")
            deps.append(())
        elif op == ca.OP_OUTPUT:
            lines.append(store.format(a=res[0], i=res[1]) + f" = v{slot[arg[0]]};")
            deps.append((slot[arg[0]],))
            written.add((res[0], res[1]))
            continue  # writes no slot
        elif op == ca.OP_CONST:
            lines.append(f"double v{k} = {_constant(f.instruction_constant(k))};")
            deps.append(())
        elif op in _UNARY:
            lines.append(f"double v{k} = " + _UNARY[op].format(f"v{slot[arg[0]]}") + ";")
            deps.append((slot[arg[0]],))
        elif op in _BINARY:
            a, b = slot[arg[0]], slot[arg[1]]
            lines.append(f"double v{k} = " + _BINARY[op].format(f"v{a}", f"v{b}") + ";")
            deps.append((a, b))
        else:
            raise UnsupportedOperation(f"CasADi operation {op} in {f.name()}")
        slot[res[0]] = k
    first, todo = set(), [k for k in range(f.n_instructions()) if f.instruction_id(k) in _CALLS]
    while todo:
        k = todo.pop()
        if k not in first:
            first.add(k)
            todo.extend(deps[k])
    lines = [lines[k] for k in sorted(first)] + [line for k, line in enumerate(lines) if k not in first]
    for a in range(f.n_out()):  # nonzeros no instruction writes (CasADi skips structural zeros)
        lines += [store.format(a=a, i=i) + " = 0.0;" for i in range(f.nnz_out(a)) if (a, i) not in written]
    return lines


#: the libm functions the kernels' C may call, with their number of arguments
LIBM_ARITY = {
    **dict.fromkeys(("sin", "cos", "tan", "exp", "log", "asin", "acos", "atan", "sinh", "cosh", "tanh", "erf"), 1),
    **dict.fromkeys(("pow", "atan2", "fmod"), 2),
}


def libm_prototypes(text: str, vector: Collection[str]) -> str:
    """Prototypes of the :data:`LIBM_ARITY` functions ``text`` calls, in name order; those in
    ``vector`` declared ``omp declare simd`` (the compiler may then call libmvec's versions)."""
    out = []
    for name in sorted(LIBM_ARITY):
        if re.search(rf"\b{name}\(", text):
            simd = "#pragma omp declare simd notinbranch\n" if name in vector else ""
            out.append(f"{simd}double {name}({', '.join(['double'] * LIBM_ARITY[name])});\n")
    return "".join(out)


def simd_source(f: ca.Function, symbol: str, layout: str = "rows") -> str:
    """C source of ``void symbol(const double** in, double** out, long lo, long hi, long n)``.

    Evaluates states ``lo ≤ k < hi`` of ``n``; ``in[a]`` / ``out[a]`` point at
    the whole (N, nnz) (``layout="rows"``) or (nnz, N) (``"columns"``) arrays.
    Also ``void symbol_threads(const double** in, double** out, long n, long threads)``:
    all ``n`` states on up to ``threads`` threads, and ``long symbol_workers(long threads)``, how
    many (:func:`symfish.compile.threads.driver_source`).
    Raises :class:`UnsupportedOperation` for an operation it cannot emit.
    """
    return _kernel_source(as_sx(f), symbol, layout) + driver_source(symbol)


def _kernel_source(f: ca.Function, symbol: str, layout: str) -> str:
    if layout not in ("rows", "columns"):
        raise ValueError(f"layout must be 'rows' or 'columns', got {layout!r}")
    probe = _body(f, "i", "o")
    head = (
        "#define _GNU_SOURCE\n"  # the driver's sched_getcpu, pthread_attr_setaffinity_np (before any header)
        + libm_prototypes("\n".join(probe), _VECTOR_MATH)
        + f"#define BLOCK {BLOCK}\n"
        + (_TRANSPOSE if layout == "rows" else "")
        + f"void {symbol}(const double** in, double** out, long lo, long hi, long n) {{\n"
    )
    head += "".join(f"  const double* restrict i{a} = in[{a}];\n" for a in range(f.n_in()))
    head += "".join(f"  double* restrict o{a} = out[{a}];\n" for a in range(f.n_out()))
    if layout == "columns":
        body = _body(f, "i{a}[{i} * n + k]", "o{a}[{i} * n + k]")
        return (
            head
            + "  #pragma omp simd\n  for (long k = lo; k < hi; ++k) {\n"
            + "    "
            + "\n    ".join(body)
            + "\n  }\n}\n"
        )
    body = _body(f, "a{a}[{i} * BLOCK + k]", "r{a}[{i} * BLOCK + k]")
    bufs = [f"  double a{a}[{max(1, f.nnz_in(a))} * BLOCK] __attribute__((aligned(32)));" for a in range(f.n_in())]
    bufs += [f"  double r{a}[{max(1, f.nnz_out(a))} * BLOCK] __attribute__((aligned(32)));" for a in range(f.n_out())]
    # a part block (the last of a call): one loop per input entry (strided reads, contiguous writes):
    # against one loop over states with the entries inside, thread CPU time of the kernel alone,
    # 2·10⁴ states, four runs at load 3-4 (2026-12-24): paper fish RNEA 0.80-0.93×, its state floor
    # 0.79-0.89×, fish_4link mass matrix 0.74-1.02×, its inverse/forward dynamics and Jacobians
    # 0.89-1.01×; the same per output entry is 1.4× slower for the mass matrix and the Jacobians,
    # so the scatter keeps one loop. A whole block with AVX: _TRANSPOSE's pairs of entries
    gather = [
        f"      for (long k = 0; k < m; ++k) a{a}[{i} * BLOCK + k] = i{a}[(k0 + k) * {f.nnz_in(a)} + {i}];"
        for a in range(f.n_in())
        for i in range(f.nnz_in(a))
    ]
    scatter = [
        f"      for (long k = 0; k < m; ++k) for (long i = 0; i < {f.nnz_out(a)}; ++i) "
        f"o{a}[(k0 + k) * {f.nnz_out(a)} + i] = r{a}[i * BLOCK + k];"
        for a in range(f.n_out())
    ]
    wide = [(a, f.nnz_in(a)) for a in range(f.n_in()) if f.nnz_in(a) >= 2]
    loop = "      for (long k = 0; k < BLOCK; k += 4) "
    gather_avx = [f"{loop}sf_gather(a{a} + k, i{a} + (k0 + k) * {w}, {w});" for a, w in wide]
    wide = [(a, f.nnz_out(a)) for a in range(f.n_out()) if f.nnz_out(a) >= 2]
    scatter_avx = [f"{loop}sf_scatter(o{a} + (k0 + k) * {w}, r{a} + k, {w});" for a, w in wide if w <= _SCATTER_MAX]
    entries = [a for a in range(f.n_in()) for _ in range(f.nnz_in(a))]  # the input of each gather line
    narrow_in = [line for a, line in zip(entries, gather, strict=True) if f.nnz_in(a) < 2]
    narrow_out = [line for a, line in enumerate(scatter) if not 2 <= f.nnz_out(a) <= _SCATTER_MAX]

    def whole(avx: list[str], narrow: list[str], part: list[str]) -> str:
        if not avx:
            return "\n".join(part) + "\n"
        return (
            "#ifdef __AVX__\n    if (m == BLOCK) {\n"
            + "\n".join(avx)
            + "\n"
            + "\n".join(narrow)
            + ("\n" if narrow else "")
            + "    } else\n#endif\n    {\n"
            + "\n".join(part)
            + "\n    }\n"
        )

    return (
        head + "\n".join(bufs) + "\n  (void)n;\n"
        "  for (long k0 = lo; k0 < hi; k0 += BLOCK) {\n"
        "    long m = hi - k0 < BLOCK ? hi - k0 : BLOCK;\n"
        + whole(gather_avx, narrow_in, gather)
        + "    #pragma omp simd\n    for (long k = 0; k < m; ++k) {\n"
        + "      "
        + "\n      ".join(body)
        + "\n    }\n"
        + whole(scatter_avx, narrow_out, scatter)
        + "  }\n}\n"
    )
