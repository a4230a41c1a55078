"""A run's output files written as one set: staged, then committed with a manifest written last.

:mod:`symfish.infra.atomic` makes each file atomic; a study writes several (a
table, a dataset, two figures), and a run killed between them used to leave a
new ``ore.csv`` beside an old ``ore_lines.png``. :class:`FileSet` stages every
file in a hidden folder inside the output folder (same file system), so the
long part (computing, plotting) never touches the old set. Commit then

1. deletes the old ``<name>.manifest.json`` (from here on the folder is not a
   whole set),
2. renames each staged file into place (:func:`os.replace`, microseconds each),
3. writes the new manifest (file name → SHA-256) atomically, last.

A failure or kill before commit leaves the old set exactly as it was; a kill
inside the rename loop leaves a folder without a manifest, which
:func:`check_set` (used by every symfish reader of a result folder) refuses.
Files of the folder that are not in the set are never touched. A staging
folder left by a killed process is removed by the next run into that folder
(:func:`remove_stale`, called when a run starts and again before it writes).
A writer holds an exclusive :func:`fcntl.flock` on ``.lock`` in its staging
folder for as long as it lives; the kernel drops the lock when the process
dies, however it dies, so a folder whose lock can be taken is stale. (The
process id in the folder's name is not evidence: a killed writer not yet
reaped by its parent still has one, and a new process, in another container
say, may have been given the same.) A folder without ``.lock`` (from a symfish
before locks) is stale once its process is gone or it is an hour old.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from types import TracebackType

from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import ExportError

__all__ = ["FileSet", "check_set", "manifest_path", "remove_stale"]

_LOCK = ".lock"  #: the lock file a live writer holds inside its staging folder
_UNLOCKED_STALE_S = 3600.0  #: a staging folder without a lock file is stale after this long (s)


def manifest_path(out_dir: str | Path, name: str) -> Path:
    """Where the manifest of set ``name`` in ``out_dir`` lives."""
    return Path(out_dir) / f"{name}.manifest.json"


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # exists, owned by someone else
    return True


def _unlocked_stale(folder: Path) -> bool:
    """A staging folder without a lock file: being created this instant, or left by an old symfish."""
    try:
        pid = int(folder.name.split("-")[1])
        age = time.time() - folder.stat().st_mtime
    except (IndexError, ValueError, OSError):
        return False
    return not _alive(pid) or age > _UNLOCKED_STALE_S


def remove_stale(out_dir: str | Path, name: str) -> int:
    """Remove the staging folders of set ``name`` in ``out_dir`` whose writer is gone; return how many."""
    removed = 0
    for folder in Path(out_dir).glob(f".{name}.staging-*"):
        try:
            fd = os.open(folder / _LOCK, os.O_RDONLY)
        except FileNotFoundError:
            if _unlocked_stale(folder):
                shutil.rmtree(folder, ignore_errors=True)
                removed += 1
            continue
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # taken: no living writer holds it
            shutil.rmtree(folder, ignore_errors=True)
            removed += 1
        except OSError:
            pass  # a live writer's folder
        finally:
            os.close(fd)
    return removed


def _locked_staging(out_dir: Path, name: str) -> tuple[Path, int]:
    """A new staging folder and the open, locked descriptor of its ``.lock``.

    The lock file is created and locked under a temporary name and then renamed
    into place, so a ``.lock`` that another run finds is always already held.
    """
    staging = Path(tempfile.mkdtemp(prefix=f".{name}.staging-{os.getpid()}-", dir=out_dir))
    fd = os.open(staging / ".lock.new", os.O_CREAT | os.O_WRONLY, 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.replace(staging / ".lock.new", staging / _LOCK)
    return staging, fd


class FileSet:
    """Stage the files of set ``name`` and commit them into ``out_dir`` together.

    ::

        with FileSet(out, "ore") as fs:
            atomic_write_text(fs.path("ore.csv"), text)
            save(fig, fs.path("ore_map.png"))
        fs.paths  # the files written into ``out`` (manifest last)
    """

    def __init__(self, out_dir: str | Path, name: str) -> None:
        self.out_dir = Path(out_dir)
        self.name = name
        self.paths: list[Path] = []
        self._names: list[str] = []
        self._staging: Path | None = None
        self._lock: int | None = None

    def __enter__(self) -> FileSet:
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            remove_stale(self.out_dir, self.name)
            self._staging, self._lock = _locked_staging(self.out_dir, self.name)
        except OSError as exc:
            raise ExportError(f"cannot write into {str(self.out_dir)!r}: {exc.strerror or exc}") from None
        return self

    def path(self, filename: str) -> Path:
        """The staged path to write ``filename`` to (a plain name, no folders)."""
        if self._staging is None:
            raise ExportError(f"file set {self.name!r}: path() outside its 'with' block")
        if Path(filename).name != filename or filename.endswith(".manifest.json") or filename in (_LOCK, ".lock.new"):
            raise ExportError(f"file set {self.name!r}: {filename!r} is not a plain file name")
        if filename not in self._names:
            self._names.append(filename)
        return self._staging / filename

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        try:
            if kind is None:
                self._commit()
        finally:
            if self._staging is not None:
                shutil.rmtree(self._staging, ignore_errors=True)
            if self._lock is not None:
                os.close(self._lock)  # after the folder is gone: no one removes a live writer's files
            self._staging, self._lock = None, None

    def _commit(self) -> None:
        assert self._staging is not None
        missing = [n for n in self._names if not (self._staging / n).is_file()]
        if missing:
            raise ExportError(
                f"file set {self.name!r}: {', '.join(missing)} never written; "
                f"nothing in {str(self.out_dir)!r} was changed"
            )
        hashes = {n: _sha256(self._staging / n) for n in self._names}
        manifest = manifest_path(self.out_dir, self.name)
        try:
            with contextlib.suppress(FileNotFoundError):
                manifest.unlink()  # the old set stops being whole before any file changes
            for n in self._names:
                os.replace(self._staging / n, self.out_dir / n)
        except OSError as exc:
            raise ExportError(f"cannot write into {str(self.out_dir)!r}: {exc.strerror or exc}") from None
        doc = {"set": self.name, "files": hashes}
        atomic_write_text(manifest, json.dumps(doc, indent=1, sort_keys=True) + "\n")
        self.paths = [self.out_dir / n for n in self._names] + [manifest]


def check_set(out_dir: str | Path, name: str) -> dict[str, Path]:
    """The files of set ``name`` in ``out_dir`` (name → path) after checking them against the manifest.

    :class:`~symfish.infra.errors.ExportError` when the manifest is missing (a run
    was interrupted while committing, or the folder was not written by
    symfish) or a file is missing or differs from what the run wrote.
    """
    out = Path(out_dir)
    manifest = manifest_path(out, name)
    try:
        doc = json.loads(manifest.read_text())
        files = dict(doc["files"])
    except FileNotFoundError:
        raise ExportError(
            f"{str(out)!r} holds no complete {name!r} result set: {manifest.name} is "
            "missing (a run was interrupted while writing, or the folder is not a "
            "symfish result); run it again"
        ) from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ExportError(f"{str(manifest)!r} is not a symfish manifest: {exc}") from None
    paths = {}
    for fname, digest in files.items():
        path = out / fname
        if not path.is_file():
            raise ExportError(f"{str(out)!r}: {fname} of the {name!r} set is missing")
        if _sha256(path) != digest:
            raise ExportError(
                f"{str(out)!r}: {fname} is not the file of this {name!r} run "
                "(changed after it was written, or from another run)"
            )
        paths[fname] = path
    return paths
