"""`symfish upload --dry-run` plans an upload without a board; a missing port is a clear error."""

import numpy as np

from symfish.cli import main
from symfish.export import build_table, write_table
from symfish.model import load_model


def _table_file(tmp_path):
    model = load_model("paper_fish")
    t = np.arange(50) / 50.0
    angles = np.column_stack([0.3 * np.sin(2 * np.pi * t), 0.5 * np.sin(2 * np.pi * t - 1.0)])
    return write_table(build_table(model, angles, 50.0), tmp_path / "gait.json")


def test_dry_run_reports_plan(tmp_path, capsys):
    path = _table_file(tmp_path)
    assert main(["upload", str(path), "--port", "/dev/does-not-exist", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "would send" in out and "frames" in out


def test_missing_port_is_a_link_error(tmp_path, capsys):
    path = _table_file(tmp_path)
    assert main(["upload", str(path), "--port", "/dev/does-not-exist", "--timeout", "0.05"]) == 2
    assert "/dev/does-not-exist" in capsys.readouterr().err
