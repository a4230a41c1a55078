"""Session-wide test settings: a compile cache fresh for each run and a headless plot backend."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Compiled libraries go to a folder made for this run, so tests never depend on an old cache.

    Under pytest-xdist the workers share it (the run's base folder, one above
    each worker's own): a library one worker compiled the others load. Files
    appear atomically, so two workers building the same library at once each
    rename a whole file.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    cache = root / "symfish-cache"
    cache.mkdir(exist_ok=True)
    os.environ["SYMFISH_CACHE"] = str(cache)
