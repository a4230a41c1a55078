"""How many cores this process has, and whether one of them is spare.

:func:`usable_cores` counts the cores this process may run on (its CPU affinity), for the
widths of its pools; :func:`a_core_is_idle` says whether the last minute's load left one of them
spare, so that work started beside the caller (``symfish identify``'s page process,
:mod:`symfish.identify.page`) runs beside it and does not take turns with it.
"""

from __future__ import annotations

import os

__all__ = ["a_core_is_idle", "usable_cores"]


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity where the platform has one)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def a_core_is_idle() -> bool:
    """Whether this process's cores had one to spare over the last minute (1-minute load average at
    most one less than the cores it may run on)."""
    try:
        return os.getloadavg()[0] <= usable_cores() - 1
    except OSError:  # no load average on this platform
        return False
