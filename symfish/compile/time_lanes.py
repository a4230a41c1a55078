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

__all__ = ["TimeLanes", "time_lanes", "angle_lanes", "time_lanes_source", "PAD"]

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
    return _built(time_lanes_source(f, offsets, _DRAFT), name)


def angle_lanes(n: int, name: str) -> TimeLanes:
    """``F(a) → (sin a, cos a)`` of ``n`` angles (rad) in one SIMD call (libmvec's sin and cos, within
    4 ulp of libm's): an RK4 step's sin/cos of the state's angles at its start
    (:mod:`symfish.swim.stage_trig`), one call instead of ``n`` calls of ``sincos``. Built and
    named as :func:`time_lanes`' Functions."""
    a = ca.SX.sym("a")
    f = ca.Function("sincos", [a], [ca.vertcat(ca.sin(a), ca.cos(a))])
    lanes = _lanes(n)
    loop, head = lane_loop_source("lane_sincos", f, ("a",), ("sc",))
    body = f"""  double *out = ab + {lanes};
  for (k = 0; k < {lanes}; ++k) ab[k] = arg[0] ? arg[0][k < {n} ? k : {n - 1}] : 0.0;
  lane_sincos(ab, out, {lanes});
  for (j = 0; j < 2; ++j) if (res[j]) for (k = 0; k < {n}; ++k) res[j][k] = out[j * {lanes} + k];"""
    source = head + loop + _external(_DRAFT, [("a", n, 1)], [("s", n, 1), ("c", n, 1)], 3 * lanes, "ab", body)
    return _built(source, name)


def _built(draft: str, name: str) -> TimeLanes:
    """The Function of ``draft`` (C drafted under :data:`_DRAFT`), compiled and loaded under its symbol."""
    symbol = f"{name}_{hashlib.sha256(draft.encode()).hexdigest()[:16]}"
    source, flags = draft.replace(_DRAFT, symbol), simd_flags()
    obj = build_object(source, name, flags, ("gcc",))
    library = build_library("", name, flags, ("gcc",), objects=[obj])  # the object, linked alone
    return TimeLanes(load_external([symbol], library)[symbol], obj)


def _lanes(n: int) -> int:
    """``n`` lanes padded to a multiple of :data:`PAD`."""
    return max(1, math.ceil(n / PAD)) * PAD


def time_lanes_source(f: ca.Function, offsets: Sequence[Sequence[float]], name: str) -> str:
    """C of :func:`time_lanes`' Function ``name`` (module docstring)."""
    f = as_sx(f)
    args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    f = ca.Function(f.name(), args, [ca.densify(e) for e in f.call(args)])  # a structural zero is a 0.0
    n_p, n_T = f.nnz_in(1), f.nnz_out(0)
    times = [float(o) for group in offsets for o in group]
    lanes = _lanes(len(times))
    padded = times + [times[-1]] * (lanes - len(times))
    loop, head = lane_loop_source("lane_terms", f, ("t", "p"), ("T",))
    stores, start = [], 0
    for g, group in enumerate(offsets):
        stores.append(
            f"  if (res[{g}]) for (j = 0; j < {len(group)}; ++j) for (r = 0; r < {n_T}; ++r)"
            f" res[{g}][j * {n_T} + r] = Tb[r * {lanes} + {start} + j];"
        )
        start += len(group)
    body = f"""  double *pb = tb + {lanes}, *Tb = pb + {n_p * lanes};
  double t0 = arg[0] ? arg[0][0] : 0.0;
  for (k = 0; k < {lanes}; ++k) tb[k] = t0 + OFF[k];
  for (i = 0; i < {n_p}; ++i) for (k = 0; k < {lanes}; ++k) pb[i * {lanes} + k] = arg[1] ? arg[1][i] : 0.0;
  lane_terms(tb, pb, Tb, {lanes});
""" + "\n".join(stores)
    offs = f"static const double OFF[{lanes}] = {{{', '.join(repr(t) for t in padded)}}};\n"
    outs = [(f"T{g}", n_T, len(group)) for g, group in enumerate(offsets)]
    return (
        head + loop + offs + _external(name, [("t0", 1, 1), ("p", n_p, 1)], outs, (1 + n_p + n_T) * lanes, "tb", body)
    )


def _external(
    name: str, ins: list[tuple[str, int, int]], outs: list[tuple[str, int, int]], n_work: int, buffer: str, body: str
) -> str:
    """C of a CasADi external ``name`` with dense inputs and outputs ``(name, rows, columns)``: the
    function (its ``body`` sees ``arg``, ``res`` and ``buffer``, the 64-byte aligned start of a work
    vector of ``n_work`` doubles that CasADi hands it, and the counters ``i, j, k, r``) and the
    metadata ``casadi.external`` reads."""
    sparsity = "".join(
        f"static const long long sp_{kind}{i}[3] = {{{rows}, {cols}, 1}};\n"
        for kind, group in (("in", ins), ("out", outs))
        for i, (_, rows, cols) in enumerate(group)
    )

    def table(kind: str, group: list, ctype: str, item) -> str:  # noqa: ANN001
        entries = ", ".join(item(i, g) for i, g in enumerate(group))
        return (
            f"const {ctype} {name}_{kind}(long long i) {{\n  static const {ctype} t[] = {{{entries}}};\n"
            f"  return i >= 0 && i < {len(group)} ? t[i] : 0;\n}}\n"
        )

    return (
        "#include <stdint.h>\n"
        + sparsity
        + f"""int {name}(const double** arg, double** res, long long* iw, double* w, int mem) {{
  double* {buffer} = (double*)(((uintptr_t)w + 63) & ~(uintptr_t)63);  /* the work vector, 64-byte aligned */
  long i, j, k, r;
{body}
  (void)i; (void)j; (void)k; (void)r; (void)iw; (void)mem;
  return 0;
}}
int {name}_checkout(void) {{ return 0; }}
void {name}_release(int mem) {{ (void)mem; }}
void {name}_incref(void) {{}}
void {name}_decref(void) {{}}
long long {name}_n_in(void) {{ return {len(ins)}; }}
long long {name}_n_out(void) {{ return {len(outs)}; }}
int {name}_work(long long* sz_arg, long long* sz_res, long long* sz_iw, long long* sz_w) {{
  if (sz_arg) *sz_arg = {len(ins)};
  if (sz_res) *sz_res = {len(outs)};
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = {n_work + 8};
  return 0;
}}
"""
        + table("name_in", ins, "char*", lambda i, g: f'"{g[0]}"')
        + table("name_out", outs, "char*", lambda i, g: f'"{g[0]}"')
        + table("sparsity_in", ins, "long long*", lambda i, g: f"sp_in{i}")
        + table("sparsity_out", outs, "long long*", lambda i, g: f"sp_out{i}")
    )
