"""A function of time at a block of times at once, one time per SIMD lane, as a CasADi external.

:func:`time_lanes` turns an SX function ``f(t, p) → T`` (a swim's time terms: the joint wave and
what follows from it, :func:`symfish.swim.step.time_split`) into a compiled CasADi Function

``F(t0, p) → (T_0, T_1, …)``,  column ``j`` of ``T_g`` = ``f(t0 + offsets[g][j], p)``

whose times are the lanes of one loop under ``#pragma omp simd``, built by GCC with glibc's
libmvec for sin, cos, atan2, … (:mod:`symfish.compile.lanes`' emitter and flags at the host's
vector width, :func:`symfish.compile.simd.simd_flags`): an RK4 swim's time terms at the
``2K`` stage times of a sample are one call instead of ``2K`` scalar evaluations. The lanes are
padded to a multiple of :data:`PAD` (copies of the last time).

``F`` is CasADi's calling convention (``F(arg, res, iw, w, mem)`` with the metadata
``casadi.external`` reads; its lane buffers are the work vector ``w`` CasADi hands it, not the
stack, whatever the number of times), so it is a node of a CasADi graph: a generated swim that calls it
declares it and links :attr:`TimeLanes.object`, the same code compiled once. Accuracy: as
:mod:`symfish.compile.lanes`' (IEEE double in CasADi's order, libmvec within 4 ulp where libm is
within 1): the same terms as ``f``'s to rounding. It builds with GCC only; where it cannot
(another compiler, an operation it cannot emit), :func:`time_lanes` raises
:class:`~symfish.infra.errors.CompileError` or
:class:`~symfish.compile.simd.UnsupportedOperation` and the caller keeps the scalar terms.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from symfish.compile.cache import build_library, build_object, load_external
from symfish.compile.lanes import lane_loop_source
from symfish.compile.simd import as_sx, simd_flags

__all__ = ["TimeLanes", "time_lanes", "time_lanes_source", "PAD"]

#: lanes are padded to a multiple of this: 8 doubles, one AVX-512 vector (two AVX2 ones)
PAD = 8
_DRAFT = "symfish_time_lanes_draft"  #: the symbol a source is drafted under, before its hash names it


@dataclass(frozen=True)
class TimeLanes:
    """:func:`time_lanes`' answer: the loaded Function and the object file a generated caller links."""

    function: ca.Function
    object: Path


def time_lanes(f: ca.Function, offsets: Sequence[Sequence[float]], name: str) -> TimeLanes:
    """``f(t, p) → T`` (an SX function of a scalar time, s, and parameters) at ``t0 + offsets[g][j]``
    (s) as the compiled Function ``F(t0, p) → (T_g)`` (module docstring), built once per source in
    the compile cache. Its symbol is ``name`` and the hash of its code: two such Functions in one
    process (or one generated swim) never share a symbol."""
    draft = time_lanes_source(f, offsets, _DRAFT)
    symbol = f"{name}_{hashlib.sha256(draft.encode()).hexdigest()[:16]}"
    source, flags = draft.replace(_DRAFT, symbol), simd_flags()
    obj = build_object(source, name, flags, ("gcc",))
    library = build_library(source, name, flags, ("gcc",))
    return TimeLanes(load_external([symbol], library)[symbol], obj)


def time_lanes_source(f: ca.Function, offsets: Sequence[Sequence[float]], name: str) -> str:
    """C of :func:`time_lanes`' Function ``name`` (module docstring)."""
    f = as_sx(f)
    n_p, n_T = f.nnz_in(1), f.nnz_out(0)
    times = [float(o) for group in offsets for o in group]
    lanes = max(1, math.ceil(len(times) / PAD)) * PAD
    padded = times + [times[-1]] * (lanes - len(times))
    loop, head = lane_loop_source("lane_terms", f, ("t", "p"), ("T",))
    stores, start = [], 0
    for g, group in enumerate(offsets):
        stores.append(
            f"  if (res[{g}]) for (j = 0; j < {len(group)}; ++j) for (r = 0; r < {n_T}; ++r)"
            f" res[{g}][j * {n_T} + r] = Tb[r * {lanes} + {start} + j];"
        )
        start += len(group)
    sparsity_out = "".join(
        f"static const long long sp_out{g}[3] = {{{n_T}, {len(grp)}, 1}};\n" for g, grp in enumerate(offsets)
    )
    n_out = len(offsets)
    return (
        head
        + "#include <stdint.h>\n"
        + loop
        + f"""
static const double OFF[{lanes}] = {{{", ".join(repr(t) for t in padded)}}};
static const long long sp_t[3] = {{1, 1, 1}}, sp_p[3] = {{{n_p}, 1, 1}};
{sparsity_out}
int {name}(const double** arg, double** res, long long* iw, double* w, int mem) {{
  double* tb = (double*)(((uintptr_t)w + 63) & ~(uintptr_t)63);  /* the work vector, 64-byte aligned */
  double *pb = tb + {lanes}, *Tb = pb + {n_p * lanes};
  double t0 = arg[0] ? arg[0][0] : 0.0;
  long i, j, k, r;
  for (k = 0; k < {lanes}; ++k) tb[k] = t0 + OFF[k];
  for (i = 0; i < {n_p}; ++i) for (k = 0; k < {lanes}; ++k) pb[i * {lanes} + k] = arg[1] ? arg[1][i] : 0.0;
  lane_terms(tb, pb, Tb, {lanes});
{chr(10).join(stores)}
  (void)iw; (void)w; (void)mem;
  return 0;
}}
int {name}_checkout(void) {{ return 0; }}
void {name}_release(int mem) {{ (void)mem; }}
void {name}_incref(void) {{}}
void {name}_decref(void) {{}}
long long {name}_n_in(void) {{ return 2; }}
long long {name}_n_out(void) {{ return {n_out}; }}
const char* {name}_name_in(long long i) {{ return i == 0 ? "t0" : i == 1 ? "p" : 0; }}
const char* {name}_name_out(long long i) {{
  static const char* names[] = {{{", ".join(f'"T{g}"' for g in range(n_out))}}};
  return i >= 0 && i < {n_out} ? names[i] : 0;
}}
const long long* {name}_sparsity_in(long long i) {{ return i == 0 ? sp_t : i == 1 ? sp_p : 0; }}
const long long* {name}_sparsity_out(long long i) {{
  static const long long* sp[] = {{{", ".join(f"sp_out{g}" for g in range(n_out))}}};
  return i >= 0 && i < {n_out} ? sp[i] : 0;
}}
int {name}_work(long long* sz_arg, long long* sz_res, long long* sz_iw, long long* sz_w) {{
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = {n_out};
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = {(1 + n_p + n_T) * lanes + 8};
  return 0;
}}
"""
    )
