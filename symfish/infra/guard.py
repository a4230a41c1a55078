"""The one guard every symfish file reader goes through: size, nesting, foreign errors, warnings.

A reader calls :func:`read_input` instead of ``Path.read_bytes``: a file larger
than its kind's limit (:data:`LIMITS_MB`) is refused from its size alone,
before a byte is parsed, with an error naming the limit and how to raise it
(the environment variable :data:`LIMIT_ENV`, in MB, raises every kind's limit
to at least that value). Parsed documents (TOML, JSON) are checked by
:func:`check_depth` against :data:`MAX_DEPTH` levels of nested tables and
arrays; a document nested past what Python's parsers recurse through
(``RecursionError``) is refused the same way by :func:`guarded`.

:func:`guarded` is the fence around third-party parsers and the numbers
computed from what they return: any exception that is not a
:class:`~symfish.infra.errors.SymfishError` (``KeyError``, ``IndexError``,
``struct.error`` … from a corrupted file) becomes the reader's own error class
naming the file; a numeric warning (NumPy/SciPy ``RuntimeWarning``: overflow,
invalid value) raised inside becomes that error too, and other library
warnings are silenced instead of reaching the terminal.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from symfish.infra.errors import BadValue, SymfishError

__all__ = ["LIMITS_MB", "LIMIT_ENV", "MAX_DEPTH", "input_limit", "read_input", "check_depth", "guarded"]

#: Largest file (MB) each kind of input may be. A model or scenario is a page of
#: text (the bundled ones are < 10 kB); a URDF of a 12-joint chain with meshes
#: referenced by name is < 1 MB; a marker recording of 20 markers at 240 fps
#: for 10 minutes is ≈ 60 MB of CSV; a result file of a large sweep ≈ 100 MB;
#: a setpoint table for a board is < 100 kB (the Mega's flash is 256 kB).
LIMITS_MB: dict[str, float] = {
    "model": 4.0,
    "scenario": 1.0,
    "URDF": 8.0,
    "marker": 128.0,
    "result": 1024.0,
    "table": 16.0,
}
LIMIT_ENV = "SYMFISH_MAX_INPUT_MB"  #: raises every limit of :data:`LIMITS_MB` to at least this (MB)
#: Deepest nesting of tables and arrays in a TOML or JSON input (the formats use ≤ 4).
MAX_DEPTH = 32


def input_limit(kind: str) -> int:
    """The size limit (bytes) of ``kind`` (a key of :data:`LIMITS_MB`), raised by :data:`LIMIT_ENV`."""
    limit = LIMITS_MB[kind]
    raw = os.environ.get(LIMIT_ENV, "").strip()
    if raw:
        try:
            wanted = float(raw)
        except ValueError:
            wanted = math.nan
        if not (math.isfinite(wanted) and wanted > 0):
            raise SymfishError(f"environment variable {LIMIT_ENV}={raw!r}: must be a positive number of MB")
        limit = max(limit, wanted)
    return int(limit * 1024 * 1024)


def read_input(path: str | Path, kind: str, error: type[SymfishError]) -> bytes:
    """The bytes of ``path``, a ``kind`` file; ``error`` if it cannot be read or is over its size limit."""
    p = Path(path)
    limit = input_limit(kind)
    try:
        size = p.stat().st_size
        if size > limit:
            raise error(
                f"{kind} file {str(p)!r} is too large",
                [
                    BadValue(
                        "file size",
                        f"{size / 1048576:.3g} MB",
                        f"at most {limit / 1048576:.3g} MB for a {kind} file (set {LIMIT_ENV}=<MB> to raise it)",
                        str(p),
                    )
                ],
            )
        with p.open("rb") as fh:
            raw = fh.read(limit + 1)  # a file that grew since stat() is cut off here
    except OSError as exc:
        raise error(f"cannot read {kind} file {str(p)!r}: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise error(
            f"{kind} file {str(p)!r} is too large (more than {limit / 1048576:.3g} MB; "
            f"set {LIMIT_ENV}=<MB> to raise it)"
        )
    return raw


def check_depth(data: Any, file: str, error: type[SymfishError], limit: int = MAX_DEPTH) -> None:
    """``error`` naming the field if ``data`` nests tables/arrays deeper than ``limit`` levels."""
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    while stack:
        value, where, depth = stack.pop()
        if depth > limit:
            raise error(
                f"{file}: nested too deeply",
                [
                    BadValue(
                        where or "document", f"more than {limit} levels", f"at most {limit} nested tables/arrays", file
                    )
                ],
            )
        if isinstance(value, Mapping):
            stack.extend((v, f"{where}.{k}" if where else str(k), depth + 1) for k, v in value.items())
        elif isinstance(value, list | tuple):
            stack.extend((v, f"{where}[{i}]", depth + 1) for i, v in enumerate(value))


@contextlib.contextmanager
def guarded(error: type[SymfishError], file: str, what: str) -> Iterator[None]:
    """Turn a foreign exception or a numeric warning inside the block into ``error``.

    ``what`` says what the file failed to be, e.g. ``"a NetCDF file"``. A
    :class:`SymfishError` passes through unchanged.
    """
    numpy = sys.modules.get("numpy")  # a reader that computes with NumPy has loaded it already;
    # the TOML readers do not, and the command line reads model files without loading it
    raising = numpy.errstate(all="raise") if numpy else contextlib.nullcontext()
    with warnings.catch_warnings(), raising:
        warnings.simplefilter("ignore")  # a library's deprecation notice is not the user's business
        warnings.simplefilter("error", RuntimeWarning)  # overflow, invalid value: the file is bad
        try:
            yield
        except SymfishError:
            raise
        except RecursionError:
            raise error(
                f"{file}: nested too deeply to be {what}",
                [
                    BadValue(
                        "document", "deeper than Python's parser recursion", f"at most {MAX_DEPTH} nested levels", file
                    )
                ],
            ) from None
        except MemoryError:
            raise error(f"{file}: not {what} (it asks for more memory than there is)") from None
        except Exception as exc:  # noqa: BLE001 - the fence: whatever a parser raises on a bad file
            detail = str(exc)[:200] or "no detail"
            raise error(f"{file}: not {what} ({type(exc).__name__}: {detail})") from None
