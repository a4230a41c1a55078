"""A field reader that validates a parsed TOML table and collects problems.

Every accessor records a :class:`~symfish.infra.errors.BadValue` instead of raising,
so a whole file is checked in one pass and every mistake is reported at once.
Accessors return a harmless placeholder when a field is bad; the caller raises
once at the end with :meth:`Reader.raise_if_any`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from symfish.infra.errors import BadValue, SymfishError
from symfish.infra.guard import check_depth, guarded, read_input
from symfish.model.bounds import Bound

__all__ = ["Reader", "read_toml"]


class Reader:
    """Collects problems while reading fields of one file."""

    def __init__(self, file: str | None) -> None:
        self.file = file
        self.problems: list[BadValue] = []

    def fail(self, field: str, value: Any, allowed: str) -> None:
        """Record one problem."""
        self.problems.append(BadValue(field, value, allowed, self.file))

    def reported(self, *fields: str) -> bool:
        """Whether a problem is already reported on one of ``fields`` (or an entry of one, ``field[i]``)."""
        return any(p.field == f or p.field.startswith(f + "[") for p in self.problems for f in fields)

    def table(self, data: Any, key: str, path: str, required: bool = True) -> dict:
        """A sub-table; ``{}`` when missing or not a table."""
        if not isinstance(data, Mapping):
            return {}
        value = data.get(key)
        if value is None:
            if required:
                self.fail(_join(path, key), None, "required table is missing")
            return {}
        if not isinstance(value, Mapping):
            self.fail(_join(path, key), value, "must be a table")
            return {}
        return dict(value)

    def tables(self, data: Mapping, key: str, path: str, max_count: int) -> list[dict]:
        """An array of tables with at least one and at most ``max_count`` entries."""
        value = data.get(key)
        field = _join(path, key)
        if value is None:
            self.fail(field, None, f"required array of tables [[{key}]] is missing")
            return []
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            self.fail(field, value, f"must be an array of tables [[{key}]]")
            return []
        if not 1 <= len(value) <= max_count:
            self.fail(field, f"{len(value)} entries", f"between 1 and {max_count} entries")
            return [dict(v) for v in value[:max_count]]
        return [dict(v) for v in value]

    def number(
        self,
        data: Mapping,
        key: str,
        path: str,
        *,
        lo: float | None = None,
        hi: float | None = None,
        strict_lo: bool = False,
        default: float | None = None,
    ) -> float:
        """A finite real number within [lo, hi] (or (lo, hi] when ``strict_lo``)."""
        field = _join(path, key)
        value = data.get(key, default) if isinstance(data, Mapping) else None
        if value is None:
            self.fail(field, None, _range_text(lo, hi, strict_lo, "required number"))
            return _placeholder(lo, hi)
        if isinstance(value, bool) or not isinstance(value, int | float) or not _fits_float(value):
            self.fail(field, value, _range_text(lo, hi, strict_lo, "must be a number (SI unit in key)"))
            return _placeholder(lo, hi)
        value = float(value)
        below = lo is not None and (value <= lo if strict_lo else value < lo)
        if not math.isfinite(value) or below or (hi is not None and value > hi):
            self.fail(field, value, _range_text(lo, hi, strict_lo, "must be finite"))
            return _placeholder(lo, hi)
        return value

    def integer(self, data: Mapping, key: str, path: str, *, lo: int, hi: int) -> int:
        """An integer within [lo, hi]."""
        field = _join(path, key)
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            self.fail(field, value, f"must be an integer in [{lo}, {hi}]")
            return lo
        return value

    def vector(self, data: Mapping, key: str, path: str, size: int, bound: Bound | None = None) -> tuple[float, ...]:
        """A list of ``size`` finite numbers, each within ``bound`` when one is given."""
        field = _join(path, key)
        value = data.get(key)
        ok = (
            isinstance(value, list)
            and len(value) == size
            and all(isinstance(v, int | float) and not isinstance(v, bool) and _fits_float(v) for v in value)
            and all(math.isfinite(float(v)) for v in value)
        )
        if not ok:
            self.fail(field, value, f"must be a list of {size} finite numbers")
            return (0.0,) * size
        if bound is not None and not all(bound.holds(float(v)) for v in value):
            self.fail(field, value, f"each {bound.text()}")
            return (0.0,) * size
        return tuple(float(v) for v in value)

    def string(
        self,
        data: Mapping,
        key: str,
        path: str,
        choices: tuple[str, ...] | None = None,
        default: str | None = None,
    ) -> str:
        """A non-empty string, optionally one of ``choices``."""
        field = _join(path, key)
        value = data.get(key, default) if isinstance(data, Mapping) else default
        if not isinstance(value, str) or not value.strip():
            self.fail(field, value, "must be a non-empty string")
            return choices[0] if choices else "?"
        if choices is not None and value not in choices:
            self.fail(field, value, "must be one of " + ", ".join(repr(c) for c in choices))
            return choices[0]
        return value

    def unknown_keys(self, data: Mapping, allowed: set[str], path: str) -> None:
        """Report keys that are not part of the format (typos, wrong units)."""
        for key in sorted(set(data) - allowed):
            self.fail(_join(path, key), data[key], "unknown field (check spelling and unit suffix)")

    def raise_if_any(self, error: type[SymfishError], message: str) -> None:
        """Raise ``error`` carrying every problem recorded, if there is any."""
        if self.problems:
            raise error(f"{message}: {len(self.problems)} problem(s)", self.problems)


def _fits_float(value: int | float) -> bool:
    """TOML integers are unbounded; one beyond the float range is not a number we can use."""
    return not isinstance(value, int) or abs(value) < 1e300


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _placeholder(lo: float | None, hi: float | None) -> float:
    if lo is not None:
        return max(lo, 1.0) if hi is None else (lo + hi) / 2
    return 0.0 if hi is None else min(hi, 0.0)


def _range_text(lo: float | None, hi: float | None, strict_lo: bool, base: str) -> str:
    if lo is None and hi is None:
        return base
    left = "(" if strict_lo else "["
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{base}, in {left}{lo_s}, {hi_s}]"


def read_toml(path: Path, error: type[SymfishError], kind: str) -> tuple[dict, bytes]:
    """Parse a TOML file; ``error`` (naming the file) if it cannot be read or parsed.

    Returns the table and the raw bytes (for hashing). ``kind`` names the file
    in messages and picks its size limit (:data:`symfish.infra.guard.LIMITS_MB`):
    ``"model"`` or ``"scenario"``. Nesting is bounded (:func:`symfish.infra.guard.check_depth`).
    """
    raw = read_input(path, kind, error)
    with guarded(error, str(path), "a valid TOML file"):
        try:
            data = tomllib.loads(raw.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise error(f"{path}: not a valid TOML file: {exc}") from None
    check_depth(data, str(path), error)
    return data, raw
