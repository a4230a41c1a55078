"""Atomic file writes: a reader sees the old file or the new one, never half.

The data go to a temporary file in the target's own directory (so the final
rename never crosses a file system), are flushed and ``fsync``-ed, then moved
over the target with :func:`os.replace`. On any failure the temporary file is
removed and the old target, if any, is left untouched. Parent directories are
created. Every failure is an :class:`~symfish.infra.errors.ExportError` naming the
path.
"""

from __future__ import annotations

import contextlib
import functools
import os
import stat
import tempfile
from pathlib import Path

from symfish.infra.errors import ExportError

__all__ = ["atomic_write_bytes", "atomic_write_text", "file_mode"]


@functools.cache
def _default_mode() -> int:
    """Mode of a newly created file under the process umask (0o666 & ~umask)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _target_mode(path: Path) -> int:
    """Keep an existing file's permission bits; otherwise honour the umask."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except OSError:
        return _default_mode()


def file_mode(path: str | os.PathLike[str]) -> int:
    """The permission bits a file written at ``path`` gets: an existing file's, else 0o666 & ~umask."""
    return _target_mode(Path(path))


def _fsync_dir(folder: Path) -> None:
    """Make the rename durable; best effort (not every platform allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path written.

    Raises :class:`ExportError` (naming the path and the OS reason) when the
    directory cannot be created or the file cannot be written or renamed.
    """
    target = Path(path)
    if not isinstance(data, bytes | bytearray | memoryview):
        kind = type(data).__name__
        raise ExportError(f"cannot write {str(target)!r}: data must be bytes, got {kind}")
    if target.is_dir():
        raise ExportError(f"cannot write {str(target)!r}: it is a directory")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        reason = exc.strerror or exc
        raise ExportError(f"cannot create directory {str(target.parent)!r}: {reason}") from None
    mode = _target_mode(target)
    tmp_name: str | None = None
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_name, mode)
        os.replace(tmp_name, target)
        tmp_name = None
    except OSError as exc:
        raise ExportError(f"cannot write {str(target)!r}: {exc.strerror or exc}") from None
    finally:
        if tmp_name is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp_name)
    _fsync_dir(target.parent)
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` atomically, encoded (UTF-8 by default), newlines kept as given."""
    try:
        data = text.encode(encoding)
    except (UnicodeEncodeError, LookupError) as exc:
        reason = f"text not encodable as {encoding}: {exc}"
        raise ExportError(f"cannot write {str(path)!r}: {reason}") from None
    return atomic_write_bytes(path, data)
