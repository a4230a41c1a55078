"""Generated-C compilation of the swim functions, through the shared compile cache.

:func:`compile_c` generates a function's C, compiles it once — with clang when it
is installed (:data:`SWIM_COMPILERS`), else gcc; ``$CC`` overrides — into the
content-hashed cache of :mod:`symfish.compile.cache`
(``$SYMFISH_CACHE``, default ``~/.cache/symfish``) and loads it with
``casadi.external``; the same C is never compiled twice, and a process loads
each library once. Failures raise :class:`~symfish.infra.errors.CompileError`. The C is
CasADi's with each SX function's inputs read through one pointer per input
(:func:`symfish.compile.cache.direct_inputs`): a long stage is then one straight-line block
for the compiler to schedule (but for its output stores, each behind a test of its pointer), not
one block per input entry read.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from symfish.compile.cache import build_library, direct_inputs, generate_c, load_external
from symfish.infra.caches import Memo

__all__ = ["compile_c", "SWIM_FLAGS", "SWIM_COMPILERS"]

#: ``-ffp-contract=fast`` (fused multiply-adds) is gcc's own default for C; clang's is "on"
SWIM_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=fast")
#: compilers tried in order: clang schedules the swims' long straight-line RK4 steps better
#: than gcc (same flags, IEEE semantics kept, results equal to ~1e-13; figures: the benchmarks page)
SWIM_COMPILERS = ("clang",)
_LOADED: Memo[ca.Function] = Memo("loaded swim libraries", 32)  #: per library path


def compile_c(fn: ca.Function, objects: Sequence[Path] = ()) -> tuple[ca.Function, Path]:
    """The function compiled to C (loaded from the cache when present) and its library path;
    ``objects``: the object files of the external Functions it calls
    (:class:`symfish.compile.time_lanes.TimeLanes`), linked in."""
    source = direct_inputs(generate_c([fn]))
    library = build_library(source, fn.name(), SWIM_FLAGS, SWIM_COMPILERS, objects=objects)
    return _LOADED.get(str(library), lambda: load_external([fn.name()], library)[fn.name()]), library
