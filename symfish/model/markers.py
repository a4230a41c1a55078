"""The marker layout a fish model declares: which tracked markers its recordings hold, and where.

A model file's optional ``[markers]`` table::

    [markers]
    positions_m = [0.0, 0.142, 0.357]   # each marker's distance behind marker 0 (m), column order
    tolerance_m = 0.05                  # how far a recording may be off (m), default 0.05

A recording of the fish (:mod:`symfish.markers`) must have that many markers,
and each marker's median distance from marker 0 over the recording must be
within ``tolerance_m`` of its position (:func:`symfish.markers.layout.check_layout`).
"""

from __future__ import annotations

from symfish.model.bounds import LENGTH_M
from symfish.model.fish import MAX_MARKERS, MarkerLayout
from symfish.model.validate import Reader

__all__ = ["parse_markers"]


def parse_markers(r: Reader, t: object) -> MarkerLayout | None:
    """``[markers]``: ``positions_m`` (2 to 64 distances behind marker 0, non-decreasing), ``tolerance_m``."""
    if not isinstance(t, dict):
        r.fail("markers", t, "must be a table")
        return None
    r.unknown_keys(t, {"positions_m", "tolerance_m"}, "markers")
    tolerance = r.number(t, "tolerance_m", "markers", lo=0.0, hi=1.0, strict_lo=True, default=0.05)
    value = t.get("positions_m")
    if not (isinstance(value, list) and 2 <= len(value) <= MAX_MARKERS):
        r.fail("markers.positions_m", value, f"a list of 2 to {MAX_MARKERS} distances behind marker 0 (m)")
        return None
    before = len(r.problems)
    positions = r.vector(t, "positions_m", "markers", len(value), LENGTH_M)
    if len(r.problems) == before and any(b < a for a, b in zip(positions, positions[1:], strict=False)):
        r.fail("markers.positions_m", list(positions), "non-decreasing distances behind marker 0")
    return MarkerLayout(positions, tolerance)
