"""C code generation and an on-disk cache of compiled shared libraries.

CasADi's own JIT does not cache across processes, so symfish generates C with
``casadi.CodeGenerator``, compiles it once with the system C compiler into a
shared library named by the SHA-256 of its source and flags, and loads it with
``casadi.external`` (or ``ctypes`` for batched calls) afterwards. Libraries
live in ``$SYMFISH_CACHE`` (default ``~/.cache/symfish``); files appear
atomically (compile to a temporary name, then rename), so a crash mid-build
never leaves a half-written library.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from symfish.infra.errors import CompileError

__all__ = ["cache_dir", "generate_c", "build_library", "load_external", "DEFAULT_FLAGS"]

DEFAULT_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared")


def cache_dir() -> Path:
    """The folder of compiled libraries (created on demand)."""
    path = Path(os.environ.get("SYMFISH_CACHE", Path.home() / ".cache" / "symfish"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def generate_c(functions: Sequence[ca.Function], extra: str = "") -> str:
    """C source of ``functions`` (one translation unit), plus ``extra`` C code.

    The text depends only on the functions and the CasADi version: the same
    model gives the same bytes.
    """
    cg = ca.CodeGenerator("symfish", {"with_header": False, "verbose": False})
    for f in functions:
        cg.add(f)
    return cg.dump() + extra


def _compiler(prefer: Sequence[str] = ()) -> str:
    """``$CC`` if set, else the first of ``prefer``, gcc, cc, clang that is installed."""
    for cc in (os.environ.get("CC"), *prefer, "gcc", "cc", "clang"):
        if cc and shutil.which(cc):
            return cc
    raise CompileError("no C compiler found (set CC, or install gcc: apt-get install gcc)")


def build_library(source: str, stem: str, flags: Sequence[str] = DEFAULT_FLAGS, prefer: Sequence[str] = ()) -> Path:
    """Compile ``source`` to a shared library in the cache; reuse it if present.

    ``prefer``: compilers to try before gcc (``$CC`` still wins); flags must suit every one.
    """
    cc = _compiler(prefer)
    key = hashlib.sha256("\0".join([source, cc, *flags]).encode()).hexdigest()[:20]
    target = cache_dir() / f"{stem}-{key}.so"
    if target.is_file():
        return target
    with tempfile.TemporaryDirectory(dir=cache_dir()) as tmp:
        c_file = Path(tmp) / f"{stem}.c"
        c_file.write_text(source)
        so_tmp = Path(tmp) / f"{stem}.so"
        proc = subprocess.run([cc, *flags, str(c_file), "-o", str(so_tmp), "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CompileError(f"{cc} failed on generated code for {stem}: {proc.stderr.strip()[:2000]}")
        os.replace(so_tmp, target)
    return target


def load_external(names: Sequence[str], library: Path) -> dict[str, ca.Function]:
    """Load compiled functions from a shared library as ``casadi.Function`` objects."""
    try:
        return {name: ca.external(name, str(library)) for name in names}
    except RuntimeError as exc:
        raise CompileError(f"cannot load {list(names)} from {library}: {exc}") from None
