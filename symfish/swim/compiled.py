"""Generated-C compilation of CasADi functions, cached on disk.

:func:`compile_c` writes a function's C code (``Function.generate``), hashes
it, and compiles it once with the system C compiler into
``$SYMFISH_CACHE`` (default ``~/.cache/symfish``)``/swim/<sha256>.so``; the
next call with the same C loads the shared library (``casadi.external``)
without compiling. The hash covers the code and the compiler flags, so a
change of either makes a new entry. Compilation failures raise
:class:`~symfish.errors.CompileError` with the compiler's message.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from symfish.errors import CompileError

__all__ = ["cache_dir", "compile_c", "compiler_available"]

_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared", "-fno-math-errno")
_LOADED: dict[str, ca.Function] = {}


def cache_dir() -> Path:
    """The cache folder for compiled swim functions (created on demand)."""
    default = os.path.join(os.path.expanduser("~"), ".cache", "symfish")
    root = os.environ.get("SYMFISH_CACHE") or default
    path = Path(root) / "swim"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "gcc", "cc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def compiler_available() -> bool:
    """True when a C compiler is on PATH."""
    return _compiler() is not None


def compile_c(fn: ca.Function) -> tuple[ca.Function, Path]:
    """The function compiled to C (loaded from the cache when present) and its library path."""
    cc = _compiler()
    if cc is None:
        raise CompileError("no C compiler found (tried $CC, gcc, cc, clang); "
                           "call the simulation with compiled=False")
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / f"{fn.name()}.c"
        cg = ca.CodeGenerator(src.name, {"with_header": False})
        cg.add(fn)
        cg.generate(tmp + os.sep)
        code = src.read_bytes()
        key = hashlib.sha256(code + " ".join((cc,) + _FLAGS).encode()).hexdigest()[:24]
        lib = cache_dir() / f"{fn.name()}_{key}.so"
        if str(lib) in _LOADED:
            return _LOADED[str(lib)], lib
        if not lib.exists():
            part = lib.with_suffix(f".{os.getpid()}.part")
            proc = subprocess.run([cc, *_FLAGS, str(src), "-o", str(part), "-lm"],
                                  capture_output=True, text=True, check=False)
            if proc.returncode != 0:
                raise CompileError(f"compiling {fn.name()} failed: {proc.stderr[-2000:]}")
            os.replace(part, lib)  # atomic: concurrent builders agree on one file
    out = ca.external(fn.name(), str(lib))
    _LOADED[str(lib)] = out
    return out, lib
