"""Work started on a thread of its own while the caller goes on, joined where its result is needed.

:func:`beside` is for work that holds the GIL little while the caller's own work releases it
(``symfish identify`` imports Matplotlib and draws the recordings' half of its page while the
fit's compiled replays run). The caller joins it with :meth:`Beside.result` (the work's value, or
its exception re-raised) or, on a path that no longer needs it, :meth:`Beside.discard`. While the
two share the interpreter, :func:`prompt_switching` shortens the interval after which a thread waiting
for the GIL makes its holder let go (5 ms by default): a caller coming back from compiled code then
waits at most that long for the thread beside it, not 5 ms each time.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Generic, TypeVar

__all__ = ["Beside", "beside", "prompt_switching"]

T = TypeVar("T")


class Beside(Generic[T]):
    """A call running on its own thread (:func:`beside`)."""

    def __init__(self, fn: Callable[[], T], name: str) -> None:
        self._fn = fn
        self._value: T | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._value = self._fn()
        except BaseException as exc:  # re-raised by result(), in the caller's thread
            self._error = exc

    def result(self) -> T:
        """Wait for the call; its value, or its exception raised here."""
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._value  # type: ignore[return-value]

    def discard(self, cleanup: Callable[[T], None] | None = None) -> None:
        """Wait for the call and drop its result (``cleanup`` on it first, if it succeeded); its
        exception, if any, is dropped too (the caller is already raising one of its own)."""
        self._thread.join()
        if self._error is None and cleanup is not None:
            cleanup(self._value)  # type: ignore[arg-type]


def beside(fn: Callable[[], T], name: str = "symfish-beside") -> Beside[T]:
    """Start ``fn()`` on a thread of its own now (:class:`Beside`)."""
    return Beside(fn, name)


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
