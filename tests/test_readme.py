"""The README's snippets run as written.

* ```python blocks run in order in one namespace, in a scratch folder;
* ```sh blocks run line by line there (``symfish`` is this tree's CLI; a
  ``make`` line is checked with ``make -n``, which needs the target to exist
  but runs nothing: the targets are the demo and this very suite); a line
  naming a serial port (``/dev/tty...``: it needs a board) is skipped; a line
  whose comment says ``refused`` must exit with status 2;
* ```console blocks: the ``$`` command runs and its output must be the lines
  shown (whitespace-normalised, since the terminal width wraps lines).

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


def _blocks() -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer((ROOT / "README.md").read_text())]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "200", "MPLBACKEND": "Agg"}


def _shell(line: str, cwd: Path) -> subprocess.CompletedProcess:
    words = shlex.split(line, comments=True)
    if words and words[0] == "symfish":
        line = shlex.join([sys.executable, "-m", "symfish.cli", *words[1:]])
    elif words and words[0] == "make":
        return subprocess.run(["make", "-n", *words[1:]], cwd=ROOT, capture_output=True, text=True)
    return subprocess.run(line, shell=True, cwd=cwd, capture_output=True, text=True, env=_env(),
                          timeout=600)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    folder = tmp_path_factory.mktemp("readme")
    for name in ("symfish", "ocp"):
        (folder / name).symlink_to(ROOT / name)
    return folder


def test_the_readme_has_snippets_of_every_kind():
    kinds = {kind for kind, _ in _blocks()}
    assert {"python", "sh", "console"} <= kinds


def test_readme_snippets_run_as_written(scratch, monkeypatch):
    monkeypatch.chdir(scratch)
    namespace: dict = {}
    for kind, text in _blocks():
        if kind == "python":
            exec(compile(text, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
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
