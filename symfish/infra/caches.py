"""The process's memo caches: each bounded (least recently used first out), all clearable at once.

symfish keeps expensive built objects for reuse within a process: compiled
dynamics, swimmers, IK step and joint-motion Functions, hydrodynamic
Functions, loaded C libraries and IPOPT solvers. Each lives in a named
:class:`Memo` with a ``maxsize``, so a long session that builds many models
holds at most that many of each; :func:`clear_caches` (also
``symfish.clear_caches``) empties every one, e.g. after editing a model file
in a notebook. A module's memo registers itself when the module is imported.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["Memo", "clear_caches", "memos", "register_clear"]

V = TypeVar("V")

_MEMOS: dict[str, Memo] = {}
_CLEARERS: dict[str, Callable[[], None]] = {}


class Memo(Generic[V]):
    """A named, bounded memo: ``get(key, build)`` returns the value built once per key.

    At most ``maxsize`` entries; adding one more drops the least recently used.
    """

    def __init__(self, name: str, maxsize: int) -> None:
        if maxsize < 1:
            raise ValueError(f"memo {name!r}: maxsize must be >= 1, got {maxsize}")
        self.name, self.maxsize = name, maxsize
        self._data: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.Lock()
        _MEMOS[name] = self

    def get(self, key: Hashable, build: Callable[[], V]) -> V:
        """The value for ``key``, calling ``build()`` on a miss (outside the lock)."""
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
        value = build()
        self.put(key, value)
        return value

    def put(self, key: Hashable, value: V) -> None:
        """Store ``value`` under ``key`` (replacing any), dropping the oldest beyond ``maxsize``."""
        with self._lock:
            self._data[key] = value
            self._data.move_to_end(key)
            while len(self._data) > self.maxsize:
                self._data.popitem(last=False)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._data

    def __len__(self) -> int:
        return len(self._data)

    def clear(self) -> None:
        """Drop every entry."""
        with self._lock:
            self._data.clear()


def register_clear(name: str, clear: Callable[[], None]) -> None:
    """Have :func:`clear_caches` call ``clear`` too (e.g. an ``lru_cache``'s ``cache_clear``)."""
    _CLEARERS[name] = clear


def memos() -> dict[str, Memo]:
    """Every registered memo by name (those of the modules imported so far)."""
    return dict(_MEMOS)


def clear_caches() -> None:
    """Empty every memo and registered cache of the process (compiled files on disk stay)."""
    for memo in _MEMOS.values():
        memo.clear()
    for clear in _CLEARERS.values():
        clear()
