"""Atomic writes: the old file survives any failure and no temporary file is left."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from symfish.export import SetpointTable, atomic_write_bytes, atomic_write_text, write_table
from symfish.infra import atomic as atomic_mod
from symfish.infra.errors import ExportError


def test_writes_and_creates_parent_dirs(tmp_path: Path) -> None:
    target = tmp_path / "a" / "b" / "t.txt"
    assert atomic_write_text(target, "héllo\n") == target
    assert target.read_bytes() == "héllo\n".encode()
    atomic_write_bytes(target, b"second")
    assert target.read_bytes() == b"second"
    assert os.listdir(target.parent) == ["t.txt"]


def _boom(*args: object, **kwargs: object) -> None:
    raise OSError(28, "No space left on device")


@pytest.mark.parametrize("stage", ["replace", "fsync"])
def test_failure_keeps_old_file_and_removes_temp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stage: str) -> None:
    target = tmp_path / "table.json"
    target.write_bytes(b"old")
    monkeypatch.setattr(atomic_mod.os, stage, _boom)
    with pytest.raises(ExportError) as err:
        atomic_write_bytes(target, b"new contents")
    assert str(target) in str(err.value) and "No space left" in str(err.value)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["table.json"]


def test_failure_midway_through_a_table_write(
    table: SetpointTable, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = write_table(table, tmp_path / "gait.csv")
    before = target.read_bytes()
    real_fdopen = os.fdopen

    class HalfWriter:
        def __init__(self, fh: object) -> None:
            self.fh = fh

        def __enter__(self) -> HalfWriter:
            return self

        def __exit__(self, *exc: object) -> None:
            self.fh.close()  # type: ignore[attr-defined]

        def write(self, data: bytes) -> None:
            self.fh.write(data[: len(data) // 2])  # type: ignore[attr-defined]
            raise OSError(5, "Input/output error")

    monkeypatch.setattr(atomic_mod.os, "fdopen", lambda fd, mode: HalfWriter(real_fdopen(fd, mode)))
    with pytest.raises(ExportError, match="Input/output error"):
        write_table(table, target, fmt="csv")
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["gait.csv"]


def test_directory_target_and_bad_data_refused(tmp_path: Path) -> None:
    with pytest.raises(ExportError, match="directory"):
        atomic_write_bytes(tmp_path, b"x")
    with pytest.raises(ExportError, match="bytes"):
        atomic_write_bytes(tmp_path / "x", "text")  # type: ignore[arg-type]
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ExportError, match="cannot create directory"):
        atomic_write_bytes(blocker / "sub" / "x", b"x")


def test_existing_permissions_kept(tmp_path: Path) -> None:
    target = tmp_path / "t.h"
    target.write_text("")
    target.chmod(0o640)
    atomic_write_text(target, "new")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
