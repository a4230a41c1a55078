"""Where batched work runs: this machine's cores, or a Dask distributed cluster.

An executor maps a picklable top-level function over a list of items and
returns the results in order:

* :class:`LocalExecutor` — a process pool with one worker per core this process may run on
  (:func:`~symfish.infra.background.usable_cores`) by default
  (``workers=1`` runs inline, no subprocess). On Linux the workers are
  forked, so whatever the parent already built (compiled CasADi functions,
  loaded shared libraries) is reused without rebuilding; CasADi calls hold
  the GIL, which is why threads would not help;
* :class:`DaskExecutor` — ``distributed.Client(address)`` for a scheduler
  such as ``tcp://host:port``; items are submitted with ``client.map`` and
  gathered in order. Dask is an optional extra (``pip install symfish[dask]``);
  without it a :class:`~symfish.infra.errors.MissingBackendError` says so.

:func:`get_executor` picks one from a ``scheduler`` string (``None`` → local).
"""

from __future__ import annotations

import multiprocessing as mp
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol

from symfish.infra.background import usable_cores
from symfish.infra.errors import MissingBackendError, SymfishError

__all__ = ["Executor", "ExecutorError", "LocalExecutor", "DaskExecutor", "get_executor"]


class ExecutorError(SymfishError):
    """The executor cannot run the work (e.g. the Dask scheduler is unreachable)."""


class Executor(Protocol):
    """Anything with ``imap(fn, items)`` (results in item order, as they come) and ``map``."""

    workers: int

    def imap(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        """Yield ``fn(item)`` for every item, in item order."""
        ...

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> list[Any]:
        """Apply ``fn`` to every item; results in item order."""
        ...


class LocalExecutor:
    """A process pool on this machine (``workers`` default: the cores this process may run on)."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = max(1, int(workers or usable_cores()))

    def imap(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        """Run ``fn`` over ``items`` in up to ``workers`` processes, yielding in order."""
        items = list(items)
        if self.workers == 1 or len(items) <= 1:
            yield from (fn(item) for item in items)
            return
        ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        with ProcessPoolExecutor(min(self.workers, len(items)), mp_context=ctx) as pool:
            yield from pool.map(fn, items)

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> list[Any]:
        """Run ``fn`` over ``items``; the results as a list in item order."""
        return list(self.imap(fn, items))

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self.workers})"


class DaskExecutor:
    """A Dask distributed client connected to ``address`` (e.g. ``tcp://127.0.0.1:8786``)."""

    def __init__(self, address: str, timeout_s: float = 10.0) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise MissingBackendError(
                "Dask distributed is not installed; pip install 'symfish[dask]' or run without --scheduler"
            ) from None
        self.address = address
        try:
            self.client = Client(address, timeout=timeout_s)
        except (OSError, TimeoutError) as exc:
            raise ExecutorError(
                f"cannot reach the Dask scheduler at {address} within {timeout_s:g} s: {exc}; "
                "start one (dask scheduler) or run without --scheduler"
            ) from None
        self.workers = max(1, sum(self.client.nthreads().values()))

    def imap(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        """Submit every item to the cluster; yield the results in item order."""
        for future in self.client.map(fn, list(items), pure=False):
            yield future.result()

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> list[Any]:
        """Submit every item to the cluster and gather the results in order."""
        return self.client.gather(self.client.map(fn, list(items), pure=False))

    def close(self) -> None:
        """Disconnect from the scheduler (the cluster keeps running)."""
        self.client.close()

    def __repr__(self) -> str:
        return f"DaskExecutor({self.address!r}, workers={self.workers})"


def get_executor(scheduler: str | None = None, workers: int | None = None) -> Executor:
    """``None`` → :class:`LocalExecutor` (``workers`` processes), else a Dask client."""
    if scheduler:
        return DaskExecutor(scheduler)
    return LocalExecutor(workers)
