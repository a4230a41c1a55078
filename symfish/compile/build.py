"""From a model to compiled dynamics, with C export and a cross-process JIT cache.

* :func:`build_dynamics` — derive (SymEngine) and compile (CasADi SX); memoised
  per process by the model's SHA-256.
* :func:`write_codegen` — the C code of every named function into
  ``codegen/generated/<model>/`` (deterministic bytes; checked in for the
  bundled models).
* :func:`jit_dynamics` — the same functions from a cached shared library: the
  first call compiles (~0.2 s), later processes load it without deriving
  again (a few ms), keyed by the model file's hash, CasADi's version and a
  hash of symfish's derivation/compilation sources (so a changed derivation
  never loads a stale library).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from importlib import resources
from pathlib import Path

import casadi as ca

from symfish import __version__
from symfish.compile.cache import build_library, cache_dir, generate_c, load_external, toolchain_key
from symfish.compile.functions import FUNCTION_NAMES, compile_dynamics
from symfish.compile.functionset import Dynamics
from symfish.derive.dynamics import derive_dynamics
from symfish.infra.atomic import atomic_write_text
from symfish.infra.caches import Memo
from symfish.model.fish import FishModel

__all__ = ["build_dynamics", "write_codegen", "jit_dynamics", "codegen_files"]

_MEMO: Memo[Dynamics] = Memo("compiled dynamics", 16)  #: per (model, water)


def _key(model: FishModel, water: bool) -> tuple[str, str, bool]:
    return (model.name, model.sha256 or repr(model), water)


def build_dynamics(model: FishModel, water: bool = True) -> Dynamics:
    """Derive and compile ``model`` (memoised); ``water=False`` drops added mass and buoyancy."""
    return _MEMO.get(_key(model, water), lambda: compile_dynamics(derive_dynamics(model, water=water)))


def codegen_files(dyn: Dynamics) -> dict[str, str]:
    """File name → text of the generated C source and header for ``dyn``."""
    cg = ca.CodeGenerator(f"{dyn.model_name}.c", {"with_header": True, "verbose": False})
    for name in FUNCTION_NAMES:
        cg.add(dyn.functions[name])
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + os.sep)
        return {p.name: p.read_text() for p in sorted(Path(tmp).iterdir())}


def write_codegen(dyn: Dynamics, folder: str | Path) -> list[Path]:
    """Write the C source + header into ``folder/<model>/`` atomically; return the paths."""
    target = Path(folder) / dyn.model_name
    return [atomic_write_text(target / name, text) for name, text in codegen_files(dyn).items()]


def _code_hash() -> str:
    """SHA-256 of the sources the compiled dynamics follow from (the model package, the derivation,
    the compilation and the entrained water of :mod:`symfish.water.lamb`): a change to them is a new library."""
    root = Path(str(resources.files("symfish")))
    digest = hashlib.sha256()
    folders = ("model", "derive", "compile")
    for path in sorted([*(p for f in folders for p in root.joinpath(f).glob("*.py")), root / "water" / "lamb.py"]):
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _jit_stem(model: FishModel, water: bool) -> str:
    ident = f"{model.sha256}|{water}|{__version__}|{ca.__version__}|{_code_hash()}|{toolchain_key()}"
    return f"{model.name}-{hashlib.sha256(ident.encode()).hexdigest()[:16]}"


def _read_manifest(manifest: Path) -> dict | None:
    """The cache manifest's fields, or None when it is missing or unreadable (then rebuilt)."""
    try:
        meta = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return None
    keys = ("model", "base", "names", "n_joints", "library")
    return meta if isinstance(meta, dict) and all(k in meta for k in keys) else None


def jit_dynamics(model: FishModel, water: bool = True) -> tuple[Dynamics, bool]:
    """Compiled-C dynamics from the cache; returns ``(dynamics, was_cached)``."""
    stem = _jit_stem(model, water)
    manifest = cache_dir() / f"{stem}.json"
    meta = _read_manifest(manifest)
    if meta is not None and Path(meta["library"]).is_file():
        fns = load_external(FUNCTION_NAMES, Path(meta["library"]))
        return Dynamics(meta["model"], meta["base"], tuple(meta["names"]), meta["n_joints"], fns), True
    dyn = build_dynamics(model, water)
    library = build_library(generate_c([dyn.functions[n] for n in FUNCTION_NAMES]), stem)
    meta = {
        "model": dyn.model_name,
        "base": dyn.base,
        "names": list(dyn.names),
        "n_joints": dyn.n_joints,
        "library": str(library),
    }
    # A unique temporary name per writer: processes building the same model at once
    # (multistarts, Dask workers) each rename a whole manifest, never each other's.
    atomic_write_text(manifest, json.dumps(meta, indent=1, sort_keys=True))
    fns = load_external(FUNCTION_NAMES, library)
    return Dynamics(dyn.model_name, dyn.base, dyn.names, dyn.n_joints, fns), False
