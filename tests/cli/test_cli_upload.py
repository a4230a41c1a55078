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


def test_table_wider_than_the_model_is_refused(tmp_path, capsys):
    """Limits in the file are not trusted: the model's calibration bounds them."""
    import dataclasses

    from symfish.cli.upload import check_against_model
    from symfish.infra.errors import ExportError

    model = load_model("paper_fish")
    table = build_table(model, np.zeros((10, 2)), 50.0)
    wide = dataclasses.replace(table, min_us=(100, 900), max_us=(3000, 2100))
    import pytest

    with pytest.raises(ExportError, match="not safe to upload") as info:
        check_against_model(wide, model)
    assert "body_yaw" in str(info.value)
    looser = dataclasses.replace(table, min_us=(800, 900))
    with pytest.raises(ExportError, match=r"within the model's \[900, 2100\]"):
        check_against_model(looser, model)
    check_against_model(table, model)  # the table as exported passes


def test_unwritable_output_is_exit_2_not_a_traceback(capsys):
    assert main(["derive", "paper_fish", "--codegen", "/proc/no/such/dir"]) == 2
    err = capsys.readouterr().err
    assert "/proc/no/such/dir" in err and "Traceback" not in err


def test_nan_option_is_rejected_by_the_parser(capsys):
    import pytest

    with pytest.raises(SystemExit) as info:
        main(["swim", "--dt", "nan"])
    assert info.value.code == 2
    assert "not a finite number" in capsys.readouterr().err


def test_upload_refuses_a_csv_without_integrity_lines(tmp_path, capsys):
    """Issue 11 defect 4: an edited CSV without crc16/samples_sha256 was sent (rc 0)."""
    from symfish.export import read_table

    path = write_table(read_table(_table_file(tmp_path)), tmp_path / "gait.csv")
    lines = path.read_text().splitlines(keepends=True)
    row = next(k for k, line in enumerate(lines) if line.startswith("0.020000,"))
    fields = lines[row].split(",")
    fields[1] = str(int(fields[1]) + 7)
    lines[row] = ",".join(fields)
    path.write_text("".join(line for line in lines if not line.startswith(("# crc16:", "# samples_sha256:"))))
    assert main(["upload", str(path), "--port", "/dev/does-not-exist", "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert "crc16" in err and "gait.csv" in err and "--allow-unverified" in err
    assert main(["upload", str(path), "--port", "/dev/does-not-exist", "--dry-run", "--allow-unverified"]) == 0
    out = capsys.readouterr().out
    assert "unverified" in out and "would send" in out


def test_upload_of_a_non_bundled_models_table_says_it_skipped_the_model_check(tmp_path, capsys):
    import dataclasses

    from symfish.export import read_table

    table = read_table(_table_file(tmp_path))
    mine = dataclasses.replace(table, metadata={"model": {"name": "my_fish", "sha256": "ab"}})
    path = write_table(mine, tmp_path / "mine.json")
    assert main(["upload", str(path), "--port", "/dev/does-not-exist", "--dry-run"]) == 0
    out = capsys.readouterr().out
    notes = [line for line in out.splitlines() if "skipped the model check" in line]
    assert len(notes) == 1 and "my_fish" in notes[0]
    assert main(["upload", str(_table_file(tmp_path)), "--port", "/dev/x", "--dry-run"]) == 0
    assert "skipped the model check" not in capsys.readouterr().out  # bundled: checked
