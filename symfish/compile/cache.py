"""C code generation and an on-disk cache of compiled shared libraries.

CasADi's own JIT does not cache across processes, so symfish generates C with
``casadi.CodeGenerator``, compiles it once with the system C compiler into a
shared library named by the SHA-256 of its source, flags and toolchain (the
compiler binary, and the host CPU where a flag says ``native``), and loads it with
``casadi.external`` (or ``ctypes`` for batched calls) afterwards. Libraries
live in ``$SYMFISH_CACHE`` (default ``~/.cache/symfish``); files appear
atomically (compile to a temporary name, then rename), so a crash mid-build
never leaves a half-written library.
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from symfish.infra.errors import CompileError

__all__ = [
    "cache_dir",
    "generate_c",
    "direct_inputs",
    "build_library",
    "build_object",
    "load_external",
    "toolchain_key",
    "host_cpu_field",
    "DEFAULT_FLAGS",
]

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


#: an SX function's read of one input entry in CasADi's generated C (``a007=arg[2]? arg[2][51] : 0``)
_ENTRY_READ = re.compile(r"arg\[(\d+)\]\? arg\[\1\]\[(\d+)\] : 0")
#: the first line of a generated function's body
_FUNCTION_HEAD = re.compile(
    r"^(?:static )?int \w+\(const casadi_real\*\* arg, casadi_real\*\* res, "
    r"casadi_int\* iw, casadi_real\* w, int mem\) \{\n",
    re.M,
)


def direct_inputs(source: str) -> str:
    """``source`` (:func:`generate_c`'s) with each SX function's inputs read through one pointer per
    input, ``arg[i]`` or a zero array where it is null, chosen at the function's start: CasADi tests
    ``arg[i]`` again at every entry it reads (``arg[i]? arg[i][j] : 0``), a branch each that splits
    a long straight-line function into short blocks the compiler schedules one by one. The same
    values are read (a null input still reads as zeros); other text is unchanged. The form matched
    is CasADi's for SX functions; its MX functions read ``arg[i] ? arg[i][j] : 0``, spaced, and
    pass pointers on (``arg[4] = arg[0]? arg[0] + 13 : 0``), which are left as they are."""
    heads = list(_FUNCTION_HEAD.finditer(source))
    if not heads:
        return source
    parts = [source[: heads[0].start()]]
    for k, head in enumerate(heads):
        body = source[head.end() : heads[k + 1].start() if k + 1 < len(heads) else len(source)]
        sizes: dict[int, int] = {}
        for i, j in _ENTRY_READ.findall(body):
            sizes[int(i)] = max(sizes.get(int(i), 0), int(j) + 1)
        lines = [f"  static const casadi_real sf_zeros[{max(sizes.values())}] = {{0}};\n"] if sizes else []
        lines += [f"  const casadi_real* sf_in{i} = arg[{i}] ? arg[{i}] : sf_zeros;\n" for i in sorted(sizes)]
        parts += [head.group(0), *lines, _ENTRY_READ.sub(r"sf_in\1[\2]", body)]
    return "".join(parts)


def _compiler(prefer: Sequence[str] = ()) -> str:
    """``$CC`` if set, else the first of ``prefer``, gcc, cc, clang that is installed."""
    for cc in (os.environ.get("CC"), *prefer, "gcc", "cc", "clang"):
        if cc and shutil.which(cc):
            return cc
    raise CompileError("no C compiler found (set CC, or install gcc: apt-get install gcc)")


@functools.lru_cache(maxsize=8)  # one entry per compiler name a process uses
def _toolchain(cc: str) -> str:
    """What else a library's bytes depend on: the compiler binary it resolves to.

    Its real path, size and modification time stand for its version, so an
    upgraded compiler builds anew; no process is started.
    """
    path = os.path.realpath(shutil.which(cc) or cc)
    try:
        st = os.stat(path)
    except OSError:
        return path
    return f"{path}:{st.st_size}:{st.st_mtime_ns}"


@functools.cache
def _host_cpu() -> str:
    """The host CPU that ``-march=native`` tunes for: its model and feature flags (Linux), else its name."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return f"{platform.machine()}:{platform.processor()}"
    wanted = ("vendor_id", "model name", "flags", "Features", "CPU part")
    lines = {}
    for line in text.splitlines():
        name, _, value = line.partition(":")
        name = name.strip()
        if name in wanted and name not in lines:  # the first processor's
            lines[name] = value.strip()
    return "\n".join(f"{k}={lines[k]}" for k in sorted(lines)) or platform.machine()


def host_cpu_field(name: str) -> str:
    """One of the fields of the host CPU's description the cache keys read (Linux ``/proc/cpuinfo``
    of its first processor: ``vendor_id``, ``model name``, ``flags``, ``Features``, ``CPU part``),
    or "" where it has none (any other field is "" too)."""
    for line in _host_cpu().splitlines():
        key, _, value = line.partition("=")
        if key == name:
            return value
    return ""


def _key_parts(cc: str, flags: Sequence[str]) -> list[str]:
    """The toolchain's part of a library's key: the compiler, and the CPU where a flag is ``native``."""
    native = any(f.endswith("=native") for f in flags)
    return [_toolchain(cc)] + ([_host_cpu()] if native else [])


def toolchain_key(flags: Sequence[str] = DEFAULT_FLAGS, prefer: Sequence[str] = ()) -> str:
    """The toolchain's part of a library's key (the compiler :func:`build_library` would use, and the
    CPU where a flag is ``native``), for a manifest that names a library it loads without building."""
    try:
        cc = _compiler(prefer)
    except CompileError:  # no compiler: a cached library may still load
        return "no compiler"
    return "|".join(_key_parts(cc, flags))


def build_library(
    source: str | Sequence[str],
    stem: str,
    flags: Sequence[str] = DEFAULT_FLAGS,
    prefer: Sequence[str] = (),
    unit_flags: Sequence[Sequence[str]] | None = None,
    objects: Sequence[Path] = (),
) -> Path:
    """Compile ``source`` to a shared library in the cache; reuse it if present.

    ``source`` may be several translation units: they are compiled at once, one
    compiler process each (``flags`` without ``-shared``, then the unit's own
    ``unit_flags``, e.g. ``("-O0",)`` to override the level: the last ``-O`` wins
    under gcc and clang), and linked into one library, so a large build uses
    every core. Generate each unit under a ``CodeGenerator`` name of its own:
    CasADi names a unit's exported helpers after it. ``prefer``: compilers to
    try before gcc (``$CC`` still wins); flags must suit every one. ``objects``: object
    files to link in (:func:`build_object`'s, content-named, so their names key the library; libm's
    linker script brings glibc's libmvec where they call it).
    """
    sources = [source] if isinstance(source, str) else list(source)
    extra = [tuple(f) for f in unit_flags] if unit_flags is not None else [()] * len(sources)
    if len(extra) != len(sources):
        raise CompileError(f"{stem}: {len(extra)} unit flag sets for {len(sources)} units")
    cc = _compiler(prefer)
    linked = [str(o) for o in objects]
    parts = [*sources, cc, *flags, *_key_parts(cc, flags)] + ([repr(extra)] if any(extra) else [])
    parts += [Path(o).name for o in objects]
    key = hashlib.sha256("\0".join(parts).encode()).hexdigest()[:20]
    target = cache_dir() / f"{stem}-{key}.so"
    if target.is_file():
        return target
    with tempfile.TemporaryDirectory(dir=cache_dir()) as tmp:
        so_tmp = Path(tmp) / f"{stem}.so"
        if len(sources) == 1:
            c_file = Path(tmp) / f"{stem}.c"
            c_file.write_text(sources[0])
            _run([[cc, *flags, *extra[0], str(c_file), *linked, "-o", str(so_tmp), "-lm"]], cc, stem)
        else:
            units = [Path(tmp) / f"{stem}_{i}.c" for i in range(len(sources))]
            for unit, text in zip(units, sources, strict=True):
                unit.write_text(text)
            compile_flags = [f for f in flags if f != "-shared"]
            compiles = [
                [cc, *compile_flags, *own, "-c", str(u), "-o", str(u.with_suffix(".o"))]
                for u, own in zip(units, extra, strict=True)
            ]
            _run(compiles, cc, stem)
            objs = [*(str(u.with_suffix(".o")) for u in units), *linked]
            _run([[cc, "-shared", *objs, "-o", str(so_tmp), "-lm"]], cc, stem)
        os.replace(so_tmp, target)
    return target


def build_object(source: str, stem: str, flags: Sequence[str], prefer: Sequence[str] = ()) -> Path:
    """Compile ``source`` to an object file in the cache (``flags`` without ``-shared``, then
    ``-c``), named like :func:`build_library`'s libraries by the SHA-256 of its source, flags and
    toolchain; reuse it if present. For a unit one compiler builds and another links
    (``build_library(..., objects=...)``)."""
    cc = _compiler(prefer)
    compile_flags = [f for f in flags if f != "-shared" and not f.startswith("-Wl,")]
    key = hashlib.sha256("\0".join([source, cc, *compile_flags, *_key_parts(cc, flags)]).encode()).hexdigest()[:20]
    target = cache_dir() / f"{stem}-{key}.o"
    if target.is_file():
        return target
    with tempfile.TemporaryDirectory(dir=cache_dir()) as tmp:
        c_file, o_tmp = Path(tmp) / f"{stem}.c", Path(tmp) / f"{stem}.o"
        c_file.write_text(source)
        _run([[cc, *compile_flags, "-c", str(c_file), "-o", str(o_tmp)]], cc, stem)
        os.replace(o_tmp, target)
    return target


def _run(commands: list[list[str]], cc: str, stem: str) -> None:
    """Run the compiler ``commands`` side by side; CompileError with the first failure's output."""
    procs = [subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for c in commands]
    errors = [p.communicate()[1] for p in procs]
    for p, err in zip(procs, errors, strict=True):
        if p.returncode != 0:
            raise CompileError(f"{cc} failed on generated code for {stem}: {err.strip()[:2000]}")


def load_external(names: Sequence[str], library: Path) -> dict[str, ca.Function]:
    """Load compiled functions from a shared library as ``casadi.Function`` objects."""
    try:
        return {name: ca.external(name, str(library)) for name in names}
    except RuntimeError as exc:
        raise CompileError(f"cannot load {list(names)} from {library}: {exc}") from None
