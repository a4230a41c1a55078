"""Work started on a thread of its own while the caller goes on, joined where its result is needed.

:func:`beside` is for work that holds the GIL little while the caller's own work releases it
(``symfish identify`` imports Matplotlib and draws the recordings' half of its page while the
fit's compiled replays run). The caller joins it with :meth:`Beside.result` (the work's value, or
its exception re-raised) or, on a path that no longer needs it, :meth:`Beside.discard`. While the
two share the interpreter, :func:`prompt_switching` shortens the interval after which a thread waiting
for the GIL makes its holder let go (5 ms by default): a caller coming back from compiled code then
waits at most that long for the thread beside it, not 5 ms each time. A thread beside pays only
when a core is idle (:func:`a_core_is_idle`); :func:`in_turn` makes the same call here and now,
behind the same ``result`` and ``discard``.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Generic, TypeVar

__all__ = ["Beside", "a_core_is_idle", "beside", "in_turn", "prompt_switching", "usable_cores"]

T = TypeVar("T")


class Beside(Generic[T]):
    """A call running on its own thread (:func:`beside`), or, with ``thread=False``, made here and
    now (:func:`in_turn`: the same ``result`` and ``discard``)."""

    def __init__(self, fn: Callable[[], T], name: str, thread: bool = True) -> None:
        self._fn = fn
        self._value: T | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name) if thread else None
        if self._thread is None:
            self._run()
        else:
            self._thread.start()

    def _join(self) -> None:
        if self._thread is not None:
            self._thread.join()

    def _run(self) -> None:
        try:
            self._value = self._fn()
        except BaseException as exc:  # re-raised by result(), in the caller's thread
            self._error = exc

    def result(self) -> T:
        """Wait for the call; its value, or its exception raised here."""
        self._join()
        if self._error is not None:
            raise self._error
        return self._value  # type: ignore[return-value]

    def discard(self, cleanup: Callable[[T], None] | None = None) -> None:
        """Wait for the call and drop its result (``cleanup`` on it first, if it succeeded); its
        exception, if any, is dropped too (the caller is already raising one of its own)."""
        self._join()
        if self._error is None and cleanup is not None:
            cleanup(self._value)  # type: ignore[arg-type]


def beside(fn: Callable[[], T], name: str = "symfish-beside") -> Beside[T]:
    """Start ``fn()`` on a thread of its own now (:class:`Beside`)."""
    return Beside(fn, name)


def in_turn(fn: Callable[[], T]) -> Beside[T]:
    """Call ``fn()`` here and now; its value or exception is kept for ``result`` as :func:`beside`'s is."""
    return Beside(fn, "", thread=False)


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity where the platform has one)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def a_core_is_idle() -> bool:
    """Whether this process's cores had one to spare over the last minute (1-minute load average at
    most one less than the cores it may run on). A thread beside the caller helps only then: on
    cores others keep busy the two threads' GIL handoffs cost (the preempted thread holds it)."""
    try:
        return os.getloadavg()[0] <= usable_cores() - 1
    except OSError:  # no load average on this platform
        return False


@contextmanager
def prompt_switching(seconds: float) -> Iterator[None]:
    """Within the block, ``sys.setswitchinterval`` is at most ``seconds``; the interval it had is
    restored after it."""
    before = sys.getswitchinterval()
    sys.setswitchinterval(min(before, seconds))
    try:
        yield
    finally:
        sys.setswitchinterval(before)
