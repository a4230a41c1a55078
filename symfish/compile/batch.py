"""Batched evaluation of a compiled function over many states, in C.

:class:`BatchedFunction` generates the C of one CasADi function plus a plain
loop over states, compiles it once (cached, see :mod:`symfish.compile.cache`)
and calls it through ``ctypes`` directly on NumPy memory — no conversion to
``casadi.DM``, no Python loop per state. Work is split in ``threads`` chunks
run concurrently (ctypes releases the GIL). Inputs are arrays of shape
(N, nnz_in) in C order, one state per row; outputs likewise.
"""

from __future__ import annotations

import ctypes
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
import numpy as np

from symfish.compile.cache import build_library, generate_c
from symfish.errors import CompileError

__all__ = ["BatchedFunction"]

_LOOP = """
int symfish_batch_{name}(const casadi_real** in, casadi_real** out, long long n) {{
  const casadi_real* arg[{sz_arg}]; casadi_real* res[{sz_res}];
  casadi_int iw[{sz_iw}]; casadi_real w[{sz_w}];
  long long k; int i;
  for (i = 0; i < {sz_arg}; ++i) arg[i] = 0;
  for (i = 0; i < {sz_res}; ++i) res[i] = 0;
  for (k = 0; k < n; ++k) {{
{set_args}
    if ({name}(arg, res, iw, w, 0)) return 1;
  }}
  return 0;
}}
"""


class BatchedFunction:
    """A CasADi function evaluated over N states by a compiled C loop."""

    def __init__(self, f: ca.Function, threads: int = 2) -> None:
        self.f = f
        self.threads = max(1, int(threads))
        self.nnz_in = [f.nnz_in(i) for i in range(f.n_in())]
        self.nnz_out = [f.nnz_out(i) for i in range(f.n_out())]
        lines = [f"    arg[{i}] = in[{i}] + k * {n};" for i, n in enumerate(self.nnz_in)]
        lines += [f"    res[{i}] = out[{i}] + k * {n};" for i, n in enumerate(self.nnz_out)]
        loop = _LOOP.format(name=f.name(), sz_arg=max(1, f.sz_arg()), sz_res=max(1, f.sz_res()),
                            sz_iw=max(1, f.sz_iw()), sz_w=max(1, f.sz_w()), set_args="\n".join(lines))
        self.library = build_library(generate_c([f], loop), f"batch_{f.name()}")
        lib = ctypes.CDLL(str(self.library))
        self._fn = getattr(lib, f"symfish_batch_{f.name()}")
        self._fn.restype = ctypes.c_int
        self._fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_longlong]
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None

    def _run(self, ins: list[np.ndarray], outs: list[np.ndarray], lo: int, hi: int) -> int:
        ptr = lambda a, n: a.ctypes.data + lo * n * 8
        in_p = (ctypes.c_void_p * len(ins))(*[ptr(a, n) for a, n in zip(ins, self.nnz_in, strict=True)])
        out_p = (ctypes.c_void_p * len(outs))(*[ptr(a, n) for a, n in zip(outs, self.nnz_out, strict=True)])
        return self._fn(in_p, out_p, hi - lo)

    def __call__(self, *inputs: np.ndarray, out: list[np.ndarray] | None = None) -> list[np.ndarray]:
        """Evaluate on arrays of shape (N, nnz_in[i]); return arrays (N, nnz_out[j])."""
        if len(inputs) != len(self.nnz_in):
            raise CompileError(f"{self.f.name()} takes {len(self.nnz_in)} inputs, got {len(inputs)}")
        n = int(np.shape(inputs[0])[0])
        ins = []
        for i, (a, width) in enumerate(zip(inputs, self.nnz_in, strict=True)):
            arr = np.ascontiguousarray(a, dtype=np.float64).reshape(n, -1) if width else np.zeros((n, 0))
            if arr.shape != (n, width):
                raise CompileError(f"{self.f.name()} input {self.f.name_in(i)!r} must have shape "
                                   f"({n}, {width}), got {np.shape(a)}")
            ins.append(arr)
        outs = out if out is not None else [np.empty((n, w)) for w in self.nnz_out]
        bounds = [int(b) for b in np.linspace(0, n, self.threads + 1)]
        if self._pool is None or n < 64:
            status = [self._run(ins, outs, 0, n)]
        else:
            jobs = [self._pool.submit(self._run, ins, outs, lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:])]
            status = [j.result() for j in jobs]
        if any(status):
            raise CompileError(f"{self.f.name()} reported an evaluation error")
        return outs
