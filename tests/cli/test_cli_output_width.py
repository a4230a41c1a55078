"""What the CLI prints off a terminal is never folded, whatever ``COLUMNS`` says (or if unset)."""

from __future__ import annotations

import os
import pty
from pathlib import Path

import pytest

from symfish.cli import main
from symfish.cli.console import make_console
from symfish.infra.errors import SymfishError
from symfish.interop.urdf_import import import_urdf

ARM = Path(__file__).parent.parent / "data" / "urdf" / "arm_not_dh.urdf"
WIDTHS = [None, "40"]


@pytest.fixture(params=WIDTHS, ids=["no-COLUMNS", "COLUMNS=40"])
def columns(request, monkeypatch):
    if request.param is None:
        monkeypatch.delenv("COLUMNS", raising=False)
    else:
        monkeypatch.setenv("COLUMNS", request.param)
    return request.param


def test_an_error_message_reaches_a_pipe_unfolded(columns, tmp_path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_text(ARM.read_text().replace('name="j2" type="revolute"', 'name="j2" type="continuous"'))
    with pytest.raises(SymfishError) as exc:
        import_urdf(bad)
    assert main(["import-model", str(bad), "--out", str(tmp_path / "arm.toml")]) == 2
    assert capsys.readouterr().err == f"symfish import-model: {exc.value}\n"  # the message's own lines, whole
    assert "joint 'j2'.type" in str(exc.value) and len(str(bad)) > 40


def test_a_table_reaches_a_pipe_unsqueezed(columns, capsys):
    assert main(["families"]) == 0
    out = capsys.readouterr().out
    widest = max(len(line) for line in out.splitlines())
    assert widest > 40  # laid out at its own width, not folded to the 40 columns named
    assert "…" not in out  # no cell cut short


def test_on_a_terminal_the_window_width_is_kept(monkeypatch):
    """A console on a (pseudo-)terminal fits to ``COLUMNS`` as rich does; only pipes are unbounded."""
    monkeypatch.setenv("COLUMNS", "40")
    leader, follower = pty.openpty()
    try:
        with os.fdopen(follower, "w", closefd=False) as tty:
            monkeypatch.setattr("sys.stdout", tty)
            assert make_console().width == 40
    finally:
        os.close(leader)
        os.close(follower)


def test_a_heading_rule_off_a_terminal_is_a_line_not_the_whole_layout_width(capsys):
    make_console().rule("1. dynamics")
    (line,) = capsys.readouterr().out.splitlines()
    assert "1. dynamics" in line and len(line) == 80
