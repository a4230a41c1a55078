"""Session-wide test settings: a private compile cache and a headless plot backend."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Compiled libraries go to a fresh folder, so tests never depend on an old cache."""
    os.environ["SYMFISH_CACHE"] = str(tmp_path_factory.mktemp("symfish-cache"))
