"""The snippets of the README and of the documentation pages (``docs/**/*.md``) run as written.

Each file runs in its own scratch folder and namespace:

* ```python blocks run in order in one namespace, in a scratch folder;
* ```sh blocks run line by line there (``symfish`` is this tree's CLI; a
  ``make`` line is checked with ``make -n``, which needs the target to exist
  but runs nothing: the targets are the demo and this very suite); a line
  naming a serial port (``/dev/tty...``: it needs a board) is skipped; a line
  whose comment says ``refused`` must exit with status 2;
* ```console blocks: the ``$`` command runs and its output must be the lines
  shown (whitespace-normalised, since the terminal width wraps lines);
* ```text blocks (excerpts of output) and blocks of other kinds are not run.

The scratch folder holds links to ``symfish/`` and ``ocp/`` so the paths the
README uses from the repository root work.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
PAGES = [p for p in PAGES if "_build" not in p.parts and "notebooks" not in p.parts]


def _blocks(page: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(page.read_text())]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "200", "MPLBACKEND": "Agg"}


def _shell(line: str, cwd: Path) -> subprocess.CompletedProcess:
    words = shlex.split(line, comments=True)
    if words and words[0] == "symfish":
        line = shlex.join([sys.executable, "-m", "symfish.cli", *words[1:]])
    elif words and words[0] == "make":
        return subprocess.run(["make", "-n", *words[1:]], cwd=ROOT, capture_output=True, text=True)
    return subprocess.run(line, shell=True, cwd=cwd, capture_output=True, text=True, env=_env(), timeout=600)


def _scratch(tmp_path: Path) -> Path:
    for name in ("symfish", "ocp"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def test_the_pages_have_snippets_of_every_kind():
    kinds = {kind for page in PAGES for kind, _ in _blocks(page)}
    assert {"python", "sh", "console"} <= kinds
    assert {kind for kind, _ in _blocks(ROOT / "README.md")} >= {"python", "sh"}


@pytest.mark.parametrize(
    "page",
    [p for p in PAGES if any(k in ("python", "sh", "console") for k, _ in _blocks(p))],
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_snippets_run_as_written(page, tmp_path, monkeypatch):
    scratch = _scratch(tmp_path)
    monkeypatch.chdir(scratch)
    namespace: dict = {}
    for kind, text in _blocks(page):
        if kind == "python":
            exec(compile(text, str(page.relative_to(ROOT)), "exec"), namespace)  # noqa: S102 - the page's own code
        elif kind == "sh":
            for line in text.splitlines():
                if not line.strip() or line.lstrip().startswith("#") or "/dev/tty" in line:
                    continue
                comment = line.partition(" #")[2]
                run = _shell(line, scratch)
                expected = 2 if "refused" in comment else 0
                assert run.returncode == expected, f"{line}\n{run.stdout}\n{run.stderr}"
        elif kind == "console":
            command, *shown = text.splitlines()
            assert command.startswith("$ "), command
            run = _shell(command[2:], scratch)
            printed = (run.stdout + run.stderr).split()
            assert printed == " ".join(shown).split(), f"{command}\n{run.stdout}{run.stderr}"
