"""A fixed-step rollout of many states at once, one state per SIMD lane of a C kernel.

:func:`rollout_source` turns three CasADi SX functions — ``init(x0, p) → s``
(the stepped state), ``step(s, p) → s'`` and ``out(s, p) → y`` (a sample) —
into the C of one function that, for every lane (one parameter set and initial
state each), runs ``init``, then ``N`` times ``K`` steps followed by a sample:

``int symbol(const double* x0, const double* p, double* y, double* x_end, long m)``

with ``x0`` (n_x0 × m), ``p`` (n_p × m) and ``x_end`` (n_xend × m: the first rows of the
last state) C-ordered, one lane per column, and ``y`` (m × N × n_y, ``y[(k·N + n)·n_y + r]``:
output ``r`` of lane ``k`` at sample ``n``, each lane's samples one block). Inside, the
lanes are padded to a multiple of :data:`LANES` (copies of the last) in 64-byte aligned
buffers, and every function is one loop over them under ``#pragma omp simd``, its
instruction list emitted as SSA ``double`` locals (as :mod:`symfish.compile.simd` does,
with the comparisons, ``fmin``/``fmax`` and ``if_else`` of a saturating servo as
branch-free selects: GCC 12 does not vectorise a loop that holds both a ``?:`` and a
libmvec call), so GCC evaluates 4 lanes per instruction (AVX2) and sin, cos, exp, log,
pow, atan, atan2, tanh, … are glibc libmvec's SIMD versions (most since glibc 2.35). Every
lane takes the vector path, so a lane's numbers do not depend on the other lanes or their
number. Returns 1 when it cannot allocate its buffers (or m < 1), else 0. It builds with GCC only (``#error`` under
clang or another compiler, which would not vectorise it): there, :class:`LaneRollout` raises
:class:`~symfish.infra.errors.CompileError`.

Accuracy: IEEE double in CasADi's order (no ``-ffast-math``; fused multiply-adds as GCC
contracts them, like the scalar swims' ``-ffp-contract=fast``); selects and comparisons
are C's to the bit (NaN, ±0 and ±inf included), libmvec's functions within 4 ulp where
libm's are within 1, so a swim differs from the scalar kernel's by rounding
(``tests/compile/test_lanes.py``: ≤ 1e-11 of each output's range over 2 s of the paper fish).
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import casadi as ca
import numpy as np

from symfish.compile.cache import build_library
from symfish.compile.simd import ARITHMETIC_BINARY, ARITHMETIC_UNARY, UnsupportedOperation, as_sx, libm_prototypes
from symfish.infra.errors import BadValue, CompileError, SimulationError

__all__ = ["LaneRollout", "rollout_source", "lane_loop_source", "LANES", "LANES_FLAGS", "UnsupportedOperation"]

#: lanes are padded to a multiple of this (4 doubles per AVX2 vector; 8 would suit AVX-512,
#: which :data:`LANES_FLAGS`' 256-bit preference does not use, whatever ``simd_flags()`` choose)
LANES = 4
#: the kernels' compiler flags, those of :func:`symfish.compile.simd.simd_flags` at 256-bit
#: vectors (the width they had before ``simd_flags`` chose it by the CPU) without its threads
#: (GCC, ``omp simd`` without the OpenMP runtime, libmvec, no ``-ffast-math``): kept here so that
#: a change there does not rebuild (or change) the sweeps' kernels
LANES_FLAGS = (
    "-O3",
    "-march=native",
    "-mprefer-vector-width=256",
    "-fno-math-errno",
    "-fopenmp-simd",
    "-fno-builtin-sin",
    "-fno-builtin-cos",
    "-fPIC",
    "-shared",
    "-Wl,-z,defs",
)

_UNARY = {
    **ARITHMETIC_UNARY,
    ca.OP_NOT: "SEL({0} == 0.0, 1.0, 0.0)",
    ca.OP_SIGN: "SEL({0} > 0.0, 1.0, SEL({0} < 0.0, -1.0, {0}))",  # CasADi: 0, -0 and NaN as they are
}
_BINARY = {
    **ARITHMETIC_BINARY,
    ca.OP_FMIN: "SEL(({0} < {1}) | ({1} != {1}), {0}, {1})",
    ca.OP_FMAX: "SEL(({0} > {1}) | ({1} != {1}), {0}, {1})",
    ca.OP_LT: "SEL({0} < {1}, 1.0, 0.0)",
    ca.OP_LE: "SEL({0} <= {1}, 1.0, 0.0)",
    ca.OP_EQ: "SEL({0} == {1}, 1.0, 0.0)",
    ca.OP_NE: "SEL({0} != {1}, 1.0, 0.0)",
    ca.OP_AND: "SEL(({0} != 0.0) & ({1} != 0.0), 1.0, 0.0)",
    ca.OP_OR: "SEL(({0} != 0.0) | ({1} != 0.0), 1.0, 0.0)",
    ca.OP_IF_ELSE_ZERO: "SEL({0} != 0.0, {1}, 0.0)",
}
#: the libm functions the kernels may call, each declared ``omp declare simd`` (all have a SIMD
#: version in glibc's libmvec, atan2 since 2.35)
_MATH = frozenset(("sin", "cos", "exp", "log", "tanh", "atan", "asin", "acos", "sinh", "cosh", "erf", "pow", "atan2"))


#: ``SEL(c, a, b)``: ``c ? a : b`` without a branch (bit masks), so GCC 12 vectorises a loop
#: that also calls libmvec (it does not if-convert a ``?:`` in a loop with calls). A compiler
#: other than GCC (clang under ``$CC``: it builds the kernel without vectorising it or calling
#: libmvec) stops at the ``#error``, so the build fails and the sweep uses the scalar swim.
_PREAMBLE = """#if defined(__clang__) || !defined(__GNUC__)
#error "symfish lane kernels need GCC (omp simd with libmvec): another compiler builds them scalar"
#endif
#include <stdlib.h>
#include <string.h>
static inline double symfish_sel(long long m, double a, double b) {
  long long ia, ib, r; double o;
  memcpy(&ia, &a, 8); memcpy(&ib, &b, 8); r = (ia & m) | (ib & ~m); memcpy(&o, &r, 8);
  return o;
}
#define SEL(c, a, b) symfish_sel(-(long long)(c), (a), (b))
"""


def _constant(value: float) -> str:
    if value != value:  # noqa: PLR0124 - NaN
        return '__builtin_nan("")'
    if value in (float("inf"), float("-inf")):
        return "__builtin_inf()" if value > 0 else "(-__builtin_inf())"
    return repr(float(value))


def _body(f: ca.Function, load: str, store: str, tag: str) -> list[str]:
    """``f``'s instruction list as C statements, one ``double {tag}<k>`` per instruction (SSA)."""
    slot: dict[int, int] = {}  # work-vector slot -> the instruction whose value it holds
    lines, written = [], set()
    for k in range(f.n_instructions()):
        op, arg, res = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        v = f"{tag}{k}"
        if op == ca.OP_INPUT:
            lines.append(f"double {v} = " + load.format(a=arg[0], i=arg[1]) + ";")
        elif op == ca.OP_OUTPUT:
            lines.append(store.format(a=res[0], i=res[1]) + f" = {tag}{slot[arg[0]]};")
            written.add((res[0], res[1]))
            continue  # writes no slot
        elif op == ca.OP_CONST:
            lines.append(f"double {v} = {_constant(f.instruction_constant(k))};")
        elif op in _UNARY:
            lines.append(f"double {v} = " + _UNARY[op].format(f"{tag}{slot[arg[0]]}") + ";")
        elif op in _BINARY:
            a, b = f"{tag}{slot[arg[0]]}", f"{tag}{slot[arg[1]]}"
            lines.append(f"double {v} = " + _BINARY[op].format(a, b) + ";")
        else:
            raise UnsupportedOperation(f"CasADi operation {op} in {f.name()}")
        slot[res[0]] = k
    for a in range(f.n_out()):  # nonzeros no instruction writes (CasADi skips structural zeros)
        lines += [store.format(a=a, i=i) + " = 0.0;" for i in range(f.nnz_out(a)) if (a, i) not in written]
    return lines


def _loop(name: str, f: ca.Function, ins: tuple[str, ...], outs: tuple[str, ...]) -> str:
    """``static void name(...)``: ``f`` over lanes ``0 ≤ k < mp`` of (nnz × mp) buffers."""
    body = _body(f, "IN{a}[{i} * mp + k]", "OUT{a}[{i} * mp + k]", "v")
    args = ", ".join(
        [f"const double* restrict IN{a}" for a in range(len(ins))]
        + [f"double* restrict OUT{a}" for a in range(len(outs))]
    )
    return (
        f"static void {name}({args}, long mp) {{\n"
        "  #pragma omp simd\n  for (long k = 0; k < mp; ++k) {\n    " + "\n    ".join(body) + "\n  }\n}\n"
    )


def lane_loop_source(name: str, f: ca.Function, ins: tuple[str, ...], outs: tuple[str, ...]) -> tuple[str, str]:
    """``static void name(IN0, …, OUT0, …, long mp)``: ``f`` (expanded to SX) over lanes
    ``0 ≤ k < mp`` of (nnz × mp) buffers, as the rollout kernels' own functions, and the head
    of a unit that holds it (the GCC check, ``SEL``, the libmvec declarations it needs)."""
    text = _loop(name, as_sx(f), ins, outs)
    return text, _PREAMBLE + libm_prototypes(text, _MATH)


def rollout_source(
    init: ca.Function, step: ca.Function, out: ca.Function, symbol: str, K: int, N: int, n_xend: int
) -> str:
    """C of the rollout kernel (module docstring): ``N`` samples of ``K`` steps each."""
    init, step, out = as_sx(init), as_sx(step), as_sx(out)
    n_x0, n_p = init.nnz_in(0), init.nnz_in(1)
    n_s, n_y = step.nnz_out(0), out.nnz_out(0)
    if init.nnz_out(0) != n_s or step.nnz_in(0) != n_s or out.nnz_in(0) != n_s or n_xend > n_s:
        raise UnsupportedOperation(f"{symbol}: the init, step and output functions do not share a state")
    parts = [_loop("lane_init", init, ("x", "p"), ("s",)), _loop("lane_step", step, ("s", "p"), ("s",))]
    parts.append(_loop("lane_out", out, ("s", "p"), ("y",)))
    text = "\n".join(parts)
    return (
        _PREAMBLE
        + libm_prototypes(text, _MATH)
        + text
        + f"""
int {symbol}(const double* x0, const double* p, double* y, double* x_end, long m) {{
  long mp = (m + {LANES - 1}) / {LANES} * {LANES}, k, i, n, j;
  size_t bytes = (sizeof(double) * mp * ({n_x0} + {n_p} + 2 * {n_s} + {n_y}) + 63) / 64 * 64;
  double* buf = (double*)aligned_alloc(64, bytes);  /* the same alignment at every call */
  if (!buf || m < 1) {{ free(buf); return 1; }}
  double *xb = buf, *pb = xb + {n_x0} * mp, *sa = pb + {n_p} * mp, *sb = sa + {n_s} * mp, *yb = sb + {n_s} * mp;
  for (i = 0; i < {n_x0}; ++i) for (k = 0; k < mp; ++k) xb[i * mp + k] = x0[i * m + (k < m ? k : m - 1)];
  for (i = 0; i < {n_p}; ++i) for (k = 0; k < mp; ++k) pb[i * mp + k] = p[i * m + (k < m ? k : m - 1)];
  lane_init(xb, pb, sa, mp);
  for (n = 0; n < {N}; ++n) {{
    for (j = 0; j < {K}; ++j) {{ lane_step(sa, pb, sb, mp); double* t = sa; sa = sb; sb = t; }}
    lane_out(sa, pb, yb, mp);
    for (k = 0; k < m; ++k) for (i = 0; i < {n_y}; ++i) y[(k * {N} + n) * {n_y} + i] = yb[i * mp + k];
  }}
  for (i = 0; i < {n_xend}; ++i) memcpy(x_end + i * m, sa + i * mp, sizeof(double) * m);
  free(buf);
  return 0;
}}
"""
    )


class LaneRollout:
    """The compiled kernel of :func:`rollout_source`, called on NumPy arrays through ``ctypes``.

    ``rollout(x0, p) → (y, x_end)``: ``x0`` (n_x0 × m), ``p`` (n_p × m) → ``y`` (m × N × n_y),
    ``x_end`` (n_xend × m). Raises :class:`UnsupportedOperation` for an operation the kernel
    cannot emit and :class:`~symfish.infra.errors.CompileError` when it does not build;
    a call with other shapes or no lane (m = 0) raises :class:`~symfish.infra.errors.SimulationError`
    naming them.
    """

    def __init__(
        self, init: ca.Function, step: ca.Function, out: ca.Function, name: str, K: int, N: int, n_xend: int
    ) -> None:
        symbol = f"symfish_lanes_{name}"
        source = rollout_source(init, step, out, symbol, K, N, n_xend)
        library = build_library(source, f"lanes_{name}", LANES_FLAGS)
        self._load(str(library), symbol, (init.nnz_in(0), init.nnz_in(1), out.nnz_out(0), N, n_xend))

    def _load(self, library: str, symbol: str, sizes: tuple[int, int, int, int, int]) -> None:
        try:
            self._fn = getattr(ctypes.CDLL(library), symbol)
        except OSError as exc:
            raise CompileError(f"cannot load {symbol} from {library}: {exc}") from None
        self._fn.restype = ctypes.c_int
        self._fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_long]
        self.library, self._symbol, self._sizes = Path(library), symbol, sizes
        self.n_x0, self.n_p, self.n_y, self.N, self.n_xend = sizes

    def __reduce__(self) -> tuple:
        """Pickled as its library and sizes: another process (a worker that built it) loads the
        same compiled kernel."""
        return (_loaded, (str(self.library), self._symbol, self._sizes))

    def __call__(self, x0: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x0 = np.ascontiguousarray(x0, dtype=np.float64)
        p = np.ascontiguousarray(p, dtype=np.float64)
        m = x0.shape[1] if x0.ndim == 2 else 0
        problems = [
            BadValue(name, a.shape, f"({n} × m), m ≥ 1")
            for name, a, n in (("x0", x0, self.n_x0), ("p", p, self.n_p))
            if a.shape != (n, m) or m < 1
        ]
        if problems:
            raise SimulationError("a lane rollout takes one column of x0 and p per lane", problems)
        y, x_end = np.empty((m, self.N, self.n_y)), np.empty((self.n_xend, m))
        if self._fn(x0.ctypes.data, p.ctypes.data, y.ctypes.data, x_end.ctypes.data, m):
            raise SimulationError(f"the lane rollout of {m} lanes could not allocate its buffers (out of memory)")
        return y, x_end


def _loaded(library: str, symbol: str, sizes: tuple[int, int, int, int, int]) -> LaneRollout:
    """A :class:`LaneRollout` of an already built ``library`` (unpickling)."""
    fn = LaneRollout.__new__(LaneRollout)
    fn._load(library, symbol, sizes)
    return fn
