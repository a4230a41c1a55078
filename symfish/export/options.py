"""The export stage's named choices — standard library only, so the command line lists them
without loading the stage."""

from __future__ import annotations

__all__ = ["TABLE_FORMATS"]

#: setpoint-table formats: CSV, JSON, C header (also the file suffixes)
TABLE_FORMATS: tuple[str, ...] = ("csv", "json", "h")
