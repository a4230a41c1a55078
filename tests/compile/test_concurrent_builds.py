"""Forked processes released together build the same model: all succeed, same results.

Regression test of issue 11, defect 3: ``jit_dynamics`` and ``write_codegen``
wrote to a fixed ``<name>.tmp`` before renaming it, so two processes writing
at once replaced each other's temporary file and one crashed with
``FileNotFoundError … .json.tmp -> .json``. Before the fix these tests failed
(measured: 4 processes × 10 rounds, 1–9 crashed rounds per scenario).
"""

from __future__ import annotations

import hashlib
import multiprocessing as mp
import os
import traceback
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from symfish.compile.build import build_dynamics, jit_dynamics, write_codegen
from symfish.model import load_model

PROCESSES = 4
ROUNDS = 6


def _mass(model_name: str) -> str:
    """Build via the JIT cache; the library name and a mass matrix as text."""
    dyn, _ = jit_dynamics(load_model(model_name))
    n = dyn.functions["mass_matrix"].size1_in(0)
    q = np.linspace(-0.4, 0.4, n)
    return f"{np.asarray(dyn.functions['mass_matrix'](q)).round(12).tolist()}"


def _codegen(folder: str) -> str:
    """Write the C code into ``folder``; the sha256 of every file written."""
    paths = write_codegen(build_dynamics(load_model("paper_fish")), folder)
    return ";".join(f"{p.name}:{hashlib.sha256(p.read_bytes()).hexdigest()}" for p in paths)


def _worker(barrier, queue, job: Callable[[str], str], arg: str) -> None:  # noqa: ANN001
    barrier.wait()
    try:
        queue.put(("ok", job(arg)))
    except BaseException:  # noqa: BLE001 - the parent reports it
        queue.put(("error", traceback.format_exc(limit=3)))


def _race(job: Callable[[str], str], arg: str) -> list[tuple[str, str]]:
    """Run ``job(arg)`` in PROCESSES forked processes released by one barrier."""
    ctx = mp.get_context("fork")
    barrier, queue = ctx.Barrier(PROCESSES), ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(barrier, queue, job, arg)) for _ in range(PROCESSES)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=30)
    return results


def _assert_all_equal(results: list[tuple[str, str]]) -> None:
    errors = [text for status, text in results if status != "ok"]
    assert not errors, f"{len(errors)}/{len(results)} processes failed:\n" + "\n".join(errors)
    assert len({text for _, text in results}) == 1, "processes disagree"


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("SYMFISH_CACHE", str(folder))
    build_dynamics(load_model("paper_fish"))  # derive once; the forks inherit it
    return folder


def test_concurrent_jit_into_a_clean_cache(cache: Path) -> None:
    """An empty cache: 4 compiles and 4 manifests at once (one round: each compiles)."""
    _assert_all_equal(_race(_mass, "paper_fish"))
    assert len(list(cache.glob("*.so"))) == len(list(cache.glob("*.json"))) == 1
    assert not list(cache.glob("*.tmp")), "a temporary file was left behind"


def test_concurrent_jit_with_library_but_no_manifest(cache: Path) -> None:
    """The library exists, its manifest does not: 4 processes write the manifest at once."""
    jit_dynamics(load_model("paper_fish"))
    expected = _mass("paper_fish")
    for _ in range(ROUNDS):
        for manifest in cache.glob("*.json"):
            manifest.unlink()
        results = _race(_mass, "paper_fish")
        _assert_all_equal(results)
        assert results[0][1] == expected
        assert len(list(cache.glob("*.json"))) == 1
    assert not list(cache.glob("*.tmp"))


def test_concurrent_codegen_into_one_folder(tmp_path: Path) -> None:
    """4 processes write the same C files into one folder: same bytes, no leftovers."""
    build_dynamics(load_model("paper_fish"))
    for k in range(ROUNDS):
        folder = tmp_path / f"gen{k}"
        _assert_all_equal(_race(_codegen, str(folder)))
        names = sorted(os.listdir(folder / "paper_fish"))
        assert names == ["paper_fish.c", "paper_fish.h"], names
