"""How many cores this process has, and whether one of them is spare.

:func:`usable_cores` counts the cores this process may run on (its CPU affinity), for the
widths of its pools; :func:`a_core_is_idle` says whether the last minute's load left one of them
spare, :func:`a_core_is_free` whether that or the machine's runnable tasks now (:func:`runnable_now`)
leave one, so that work started beside the caller (``symfish identify``'s page process,
:mod:`symfish.identify.page`) runs beside it and does not take turns with it.
"""

from __future__ import annotations

import os
import time

__all__ = ["a_core_is_free", "a_core_is_idle", "runnable_now", "usable_cores"]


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


def runnable_now(samples: int = 3, gap_s: float = 0.002) -> int | None:
    """The tasks runnable on the machine now, this process included: the median of ``samples``
    readings of ``/proc/loadavg``'s fourth field ``gap_s`` apart (None without it)."""
    counts = []
    try:
        for i in range(samples):
            if i:
                time.sleep(gap_s)
            with open("/proc/loadavg", encoding="ascii") as f:
                counts.append(int(f.read().split()[3].split("/")[0]))
    except (OSError, ValueError, IndexError):
        return None
    return sorted(counts)[len(counts) // 2]


def a_core_is_free() -> bool:
    """Whether a core is spare for the page's process: the last minute's load left one
    (:func:`a_core_is_idle`), or none of the other cores has a task to run
    now (:func:`runnable_now`: the minute's average lags, e.g. behind this command's own previous
    runs, or a benchmark's before it, on a machine idle since)."""
    if a_core_is_idle():
        return True
    now = runnable_now()
    return now is not None and now <= usable_cores() - 1
