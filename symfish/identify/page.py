"""identify.png drawn beside the fit by a forked child process (Linux), else here, in turn.

:func:`page_beside` forks once the recordings are read: the child shares the parent's memory
(copy on write: the model, the recordings, their gaits, the replay), imports Matplotlib and
begins the page (:func:`symfish.identify.plots.begin_fit`) while the parent fits, then waits
for the fit's poses and within-beat figures (pickled through a pipe), finishes and saves the
page, and leaves by ``os._exit`` (no interpreter teardown, nothing buffered flushed twice).
The parent writes its other files meanwhile and then reads the child's status: the PNG's
path, or the child's exception raised in the parent. A child takes no share of the parent's
GIL: a thread beside the fit overlapped it little (Matplotlib's import holds the GIL, and the
fit's replays waited for it each time they returned from compiled code, measured).

:func:`page_in_turn` is the same interface with the page begun here and now: on other
platforms, and in a process running other threads (:func:`can_fork`), where a forked child
could wait forever for a lock one of them held.
"""

from __future__ import annotations

import os
import pickle
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from symfish.infra.errors import IdentifyError

if TYPE_CHECKING:
    from symfish.identify.cases import Replay
    from symfish.identify.plots import FitPage

__all__ = ["CAN_FORK", "Page", "can_fork", "page_beside", "page_in_turn"]

#: whether :func:`page_beside` may fork at all (Linux; macOS's system libraries are not fork safe);
#: it forks only a process of one thread (:func:`can_fork`)
CAN_FORK = sys.platform.startswith("linux") and hasattr(os, "fork")


def can_fork() -> bool:
    """Whether :func:`page_beside` forks: on Linux, from a process of one thread, counted by the
    kernel (``/proc/self/task``: Python's threads and native ones, e.g. a BLAS library's pool,
    which the child would lack while their locks stay taken). ``symfish identify`` starts NumPy
    with a one-thread OpenBLAS (``OPENBLAS_NUM_THREADS``, unless set) so that it may fork."""
    return CAN_FORK and threading.active_count() == 1 and os_threads() == 1


def os_threads() -> int | None:
    """The threads of this process the kernel counts (``/proc/self/task``; None where it cannot tell)."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return None


class Page:
    """identify.png in two steps: :meth:`finish` hands the fit's poses and beats over (the page is
    saved then, or in the child while the caller goes on), :meth:`result` waits for the saved path;
    :meth:`discard` drops a page that will not be finished (nothing is written). ``process``: the
    child's process id (None: in turn), reaped once ``result`` or ``discard`` returned."""

    process: int | None = None

    def finish(self, poses: Sequence[np.ndarray], path: Path, beats: Sequence[dict]) -> None:
        raise NotImplementedError

    def result(self) -> Path:
        raise NotImplementedError

    def discard(self) -> None:
        raise NotImplementedError


class _InTurn(Page):
    def __init__(self, begin: Callable[[], FitPage], replay: Replay) -> None:
        self._page = begin()
        self._replay = replay
        self._path: Path | None = None

    def finish(self, poses: Sequence[np.ndarray], path: Path, beats: Sequence[dict]) -> None:
        try:
            self._path = self._page.finish(self._replay, poses, path, beats)
        except BaseException:
            self._page.close()
            raise

    def result(self) -> Path:
        assert self._path is not None, "finish() first"
        return self._path

    def discard(self) -> None:
        self._page.close()


def _child(begin: Callable[[], FitPage], replay: Replay, inbox: int, outbox: int) -> None:
    """The forked child's whole life (it never returns: ``os._exit``)."""
    status = 1
    try:
        with os.fdopen(inbox, "rb") as given, os.fdopen(outbox, "wb") as back:
            try:
                page = begin()
                try:
                    job = pickle.load(given)  # (poses, path, beats), or None: discard
                except EOFError:  # the parent went away (interrupted): nothing is written
                    job = None
                if job is None:
                    page.close()
                    answer: tuple[str, Any] = ("discarded", None)
                else:
                    answer = ("saved", page.finish(replay, *job))
            except BaseException as exc:  # sent back, raised in the parent
                try:
                    blob = pickle.dumps(("raised", exc))
                except Exception:
                    blob = pickle.dumps(("failed", "".join(traceback.format_exception(exc))))
                back.write(blob)
            else:
                back.write(pickle.dumps(answer))
            status = 0
    except BaseException:  # the pipe itself failed: the parent sees the status
        pass
    finally:
        os._exit(status)


class _Forked(Page):
    def __init__(self, begin: Callable[[], FitPage], replay: Replay) -> None:
        for stream in (sys.stdout, sys.stderr):  # nothing buffered is inherited (the child never flushes)
            if stream is not None:
                stream.flush()
        inbox, to_child = os.pipe()  # the parent writes the job, the child reads it
        from_child, outbox = os.pipe()  # the child writes its answer, the parent reads it
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child (its work is checked through the parent)
            try:
                os.close(to_child)
                os.close(from_child)
                _child(begin, replay, inbox, outbox)
            finally:  # nothing raised here may reach the parent's code in the child
                os._exit(1)
        os.close(inbox)
        os.close(outbox)
        self.process = pid
        self._to = os.fdopen(to_child, "wb")
        self._from = os.fdopen(from_child, "rb")
        self._reply: tuple[str, Any] | None = None

    def _send(self, job: Any) -> None:
        try:
            with self._to:
                pickle.dump(job, self._to)
        except BrokenPipeError:  # the child already left: its status says why
            pass

    def _wait(self) -> tuple[str, Any]:
        if self._reply is None:
            pid = self.process
            assert pid is not None
            with self._from:
                blob = self._from.read()
            _, status = os.waitpid(pid, 0)
            try:
                code = os.waitstatus_to_exitcode(status)
                self._reply = pickle.loads(blob) if blob else ("failed", f"its process ended (exit code {code})")
            except Exception as exc:  # an exception that does not unpickle: its text
                self._reply = ("failed", f"its process's answer did not read back ({exc})")
        return self._reply

    def finish(self, poses: Sequence[np.ndarray], path: Path, beats: Sequence[dict]) -> None:
        self._send(([np.asarray(p) for p in poses], Path(path), list(beats)))

    def result(self) -> Path:
        kind, value = self._wait()
        if kind == "saved":
            return value
        if kind == "raised":
            raise value
        raise IdentifyError(f"identify.png was not drawn: {value}")  # an answer that did not read back

    def discard(self) -> None:
        if not self._to.closed:
            self._send(None)
        self._wait()


def page_beside(begin: Callable[[], FitPage], replay: Replay) -> Page:
    """``begin()``'s page begun in a forked child while the caller goes on (:func:`can_fork`), else
    here (:func:`page_in_turn`)."""
    return _Forked(begin, replay) if can_fork() else _InTurn(begin, replay)


def page_in_turn(begin: Callable[[], FitPage], replay: Replay) -> Page:
    """``begin()``'s page begun here and now, finished here (the :class:`Page` interface)."""
    return _InTurn(begin, replay)
