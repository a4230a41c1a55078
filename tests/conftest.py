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


@pytest.fixture(scope="session")
def paper_replay():
    """Replay swimmer of the paper fish at 30 frames/s, Fourier order 1, CasADi VM (no C compile).

    Here, not in tests/identify, because the identify CLI test in tests/cli uses it too.
    """
    from symfish.identify.replay import build_replay
    from symfish.model import load_model
    from tests.helpers.identify import FPS

    return build_replay(load_model("paper_fish"), FPS, order=1, substeps=2, compiled=False)


#: the test files that take longest (measured on 2 cores: `make test`'s --durations on a fresh
#: cache, 2026-12-24 17:12-17:48 UTC), longest first: `make test` (xdist --dist loadfile
#: --no-loadscope-reorder) starts them first, so no long file is left running alone at the end
#: while the other worker idles (collection order alone put test_fin_separation's one 64 s test
#: and test_fileset's 51 s one among the last). Every other file keeps its collection order.
LONG_FILES = (
    "tests/test_docs.py",
    "tests/compile/test_simd.py",
    "tests/test_readme.py",
    "tests/swim/test_step.py",
    "tests/swim/test_level_frame.py",
    "tests/package/test_wheel.py",
    "tests/swim/test_steady.py",
    "tests/cli/test_cli_swim.py",
    "tests/optimize/test_opt_solve.py",
    "tests/swim/test_simulate.py",
    "tests/optimize/test_opt_3d.py",
    "tests/swim/test_rosw.py",
    "tests/cli/test_cli_demo.py",
    "tests/derive/test_derive_properties.py",
    "tests/swim/test_property_swim.py",
    "tests/water/test_fin_separation.py",
    "tests/test_fileset.py",
    "tests/cli/test_cli_one_path.py",
    "tests/interop/test_round_trip.py",
)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The long files first (a stable sort: within a file, and among the rest, the order is unchanged)."""
    rank = {name: i for i, name in enumerate(LONG_FILES)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))
