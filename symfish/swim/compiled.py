"""Generated-C compilation of the swim functions, through the shared compile cache.

:func:`compile_c` generates a function's C, compiles it once with the system C
compiler into the content-hashed cache of :mod:`symfish.compile.cache`
(``$SYMFISH_CACHE``, default ``~/.cache/symfish``) and loads it with
``casadi.external``; the same C is never compiled twice, and a process loads
each library once. Failures raise :class:`~symfish.errors.CompileError`.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca

from symfish.caches import Memo
from symfish.compile.cache import build_library, generate_c, load_external

__all__ = ["compile_c", "SWIM_FLAGS"]

SWIM_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared", "-fno-math-errno")
_LOADED: Memo[ca.Function] = Memo("loaded swim libraries", 32)  #: per library path


def compile_c(fn: ca.Function) -> tuple[ca.Function, Path]:
    """The function compiled to C (loaded from the cache when present) and its library path."""
    library = build_library(generate_c([fn]), fn.name(), SWIM_FLAGS)
    return _LOADED.get(str(library), lambda: load_external([fn.name()], library)[fn.name()]), library
