"""The notebooks executed in parallel into a jupyter-cache, for the site build to render.

The site build (``tests/test_docs.py``) executes every notebook, and did so one
after another inside Sphinx: the longest single step of the suite. Here they
run two at a time (jupyter-cache's ``local-parallel`` executor: each notebook
in a fresh kernel, in its own folder, as myst-nb's ``force`` mode runs it, and
with myst-nb's own execution function), and the build then takes them from the
cache (``SYMFISH_DOCS_EXECUTE=cache``, ``SYMFISH_DOCS_CACHE`` in docs/conf.py).
A notebook that failed here fails the test with its traceback; one the cache
does not match would still be executed by the build itself.

Run as ``python -m tests.helpers.docs CACHE NOTEBOOK...`` (a process of its own:
the executor forks a pool, which a pytest worker's threads should not see); it
prints one JSON object: ``{"failed": {uri: traceback}, "seconds": {uri: s}}``.
"""

from __future__ import annotations

import json
import sys

__all__ = ["TIMEOUT_S", "execute_into_cache"]

#: per cell, as docs/conf.py's ``nb_execution_timeout``
TIMEOUT_S = 900


def execute_into_cache(cache_path: str, notebooks: list[str]) -> dict[str, dict[str, object]]:
    """Execute ``notebooks`` (paths, in this order over the pool) into the jupyter-cache at ``cache_path``."""
    from jupyter_cache import get_cache
    from jupyter_cache.executors import load_executor

    cache = get_cache(cache_path)
    for path in notebooks:
        cache.add_nb_to_project(path)
    result = load_executor("local-parallel", cache).run_and_cache(timeout=TIMEOUT_S, allow_errors=False)
    failed = {}
    for uri in [*result.excepted, *result.errored]:
        record = cache.get_project_record(uri)
        failed[uri] = record.traceback or "failed (no traceback recorded)"
    seconds = {}
    for record in cache.list_cache_records():
        seconds[record.uri] = round(float((record.data or {}).get("execution_seconds", 0.0)), 1)
    return {"failed": failed, "seconds": seconds}


if __name__ == "__main__":
    print(json.dumps(execute_into_cache(sys.argv[1], sys.argv[2:])))
