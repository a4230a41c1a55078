"""The documentation site builds with no warning, and what it generates from the code is whole.

``test_the_site_builds_without_warnings`` executes every notebook once (a fresh
kernel each, two at a time: ``tests.helpers.docs``) into a scratch jupyter-cache,
and a cell that raises fails it, so this test is also the notebooks' test; then
it runs ``sphinx-build -W --keep-going -n`` (warnings and unresolved references
are errors) into a scratch folder, rendering the notebooks with those outputs
(myst-nb's ``cache`` mode). No network: the configuration has no intersphinx.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: the notebooks as the site reads them (docs/notebooks links to notebooks/), the longest first
#: so that neither process of the pool is left with a long one at the end
NOTEBOOKS = sorted(
    (DOCS / "notebooks").glob("*.ipynb"), key=lambda p: (p.name not in ("03_swim.ipynb", "04_optimize.ipynb"), p.name)
)


def _extension(name: str):
    """A module of docs/_ext (the site's own extension), loaded from its file."""
    spec = importlib.util.spec_from_file_location(name, DOCS / "_ext" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


model_fields = _extension("model_fields")


def test_every_model_field_the_reader_reads_is_described_and_no_other():
    fields = model_fields.reader_fields()
    assert set(fields) == set(model_fields.MEANING)


def test_the_field_table_records_the_readers_own_checks():
    fields = model_fields.reader_fields()
    assert fields["links[].mass_kg"].allowed == ["(0, 1000]"] and fields["links[].mass_kg"].required
    assert not fields["links[].width_m"].required and not fields["markers"].required
    assert fields["model.base"].default == "`planar`"
    assert fields["water.friction_coefficient"].allowed == ["quadratic: [0, 1]", "laminar: [0, 100]"]
    assert fields["joints[].calibration.min_us"].kind == "integer"


def test_every_public_module_is_in_the_api_reference():
    pages = "\n".join(p.read_text() for p in (DOCS / "api").glob("*.rst"))
    packages = {p.parent.name for p in (ROOT / "symfish").glob("*/__init__.py")} - {"cli", "data", "models"}
    modules = {p.stem for p in (ROOT / "symfish").glob("*.py")} - {"__init__", "__main__"}
    missing = [
        f"symfish.{m}"
        for m in sorted(packages)
        if f"symfish-api:: symfish.{m}\n" not in pages and f"automodule:: symfish.{m}\n" not in pages
    ]
    missing += [
        f"symfish.{m}" for m in sorted(modules) if not m.startswith("_") and f"automodule:: symfish.{m}\n" not in pages
    ]
    assert not missing, f"add to a page in docs/api/: {missing}"


def _execute_notebooks(cache: Path, env: dict[str, str]) -> None:
    """Every notebook executed (two at a time) into the jupyter-cache ``cache``; a failing cell fails the test."""
    done = subprocess.run(
        [sys.executable, "-m", "tests.helpers.docs", str(cache), *map(str, NOTEBOOKS)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=3000,
    )
    assert done.returncode == 0, done.stderr[-20000:]
    report = json.loads(done.stdout.splitlines()[-1])
    assert not report["failed"], "\n\n".join(f"{uri}:\n{tb[-8000:]}" for uri, tb in report["failed"].items())
    assert len(report["seconds"]) == len(NOTEBOOKS), report


def test_the_site_builds_without_warnings(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    _execute_notebooks(tmp_path / "jupyter-cache", env)
    env.update(SYMFISH_DOCS_EXECUTE="cache", SYMFISH_DOCS_CACHE=str(tmp_path / "jupyter-cache"))
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-b",
            "html",
            "-W",
            "--keep-going",
            "-n",
            "-q",
            "-d",
            str(tmp_path / "doctrees"),
            str(DOCS),
            str(tmp_path / "html"),
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=3000,
    )
    assert run.returncode == 0, run.stderr[-20000:]
    html = tmp_path / "html"
    for page in ("index", "getting-started", "guide/model-format", "benchmarks", "api/swim", "notebooks/03_swim"):
        assert (html / f"{page}.html").is_file(), page
    swim = (html / "notebooks" / "03_swim.html").read_text()
    assert "cell_output" in swim, "the notebook rendered without its outputs"
