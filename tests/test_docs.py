"""The documentation site builds with no warning, and what it generates from the code is whole.

``test_the_site_builds_without_warnings`` runs ``sphinx-build -W --keep-going -n``
(warnings and unresolved references are errors) into a scratch folder; the
build executes every notebook once (myst-nb, a fresh kernel each) and a cell
that raises fails it, so this test is also the notebooks' test. No network:
the configuration has no intersphinx.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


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


def test_the_site_builds_without_warnings(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg", "SYMFISH_DOCS_EXECUTE": "force"}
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
