"""`symfish export`: CSV, JSON, C header; deterministic; refused (nothing written) or clipped."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from symfish.cli import main
from symfish.export import read_table
from symfish.models import __file__ as models_init

PAPER = ["paper_fish", "--wave", "lh-cubic", "--c3", "0.346", "--gait-rate", "200"]


def _export(tmp_path, name, *extra):
    path = tmp_path / name
    return main(["export", *PAPER, "--out", str(path), *extra]), path


def test_csv_table_has_units_header_and_one_stretched_period(tmp_path, capsys):
    rc, path = _export(tmp_path, "gait.csv")
    assert rc == 0
    out = capsys.readouterr().out
    assert "played as 46 samples, i.e. at 1.08696 Hz instead of 1.1 Hz" in out
    lines = path.read_text().splitlines()
    assert lines[0] == "# symfish setpoint table"
    assert "# wave: lh-cubic" in lines and "# rate_hz: 50.0" in lines and "# samples: 46" in lines
    assert any(line.startswith("# units: t_s = time (s)") for line in lines)
    header = next(line for line in lines if not line.startswith("#"))
    assert header == "t_s,body_yaw_us,tail_yaw_us,body_yaw_rad,tail_yaw_rad"
    table = read_table(path)
    assert table.length == 46 and table.rate_hz == 50.0
    wave = table.metadata["wave"]
    assert wave["family"] == "lh-cubic" and wave["parameters"]["c3"] == 0.346
    assert table.metadata["gait"]["played_f_hz"] == pytest.approx(50 / 46)


def test_whole_period_is_not_stretched_and_periods_repeat(tmp_path, capsys):
    rc, path = _export(tmp_path, "gait.json", "--rate", "55", "--periods", "2")
    assert rc == 0
    assert "played as" not in capsys.readouterr().out
    doc = json.loads(path.read_text())
    table = read_table(path)
    assert table.length == 100 and (table.pulses_us[:50] == table.pulses_us[50:]).all()
    assert doc["metadata"]["wave"]["parameters"]["f"] == 1.1


def test_c_header_defines_and_compiles(tmp_path):
    rc, path = _export(tmp_path, "table.h", "--format", "h")
    assert rc == 0
    text = path.read_text()
    for line in (
        "#define SYMFISH_TABLE_JOINTS 2",
        "#define SYMFISH_TABLE_LENGTH 46",
        "#define SYMFISH_TABLE_RATE_HZ 50",
    ):
        assert line in text
    assert "PROGMEM = {" in text and "#define SYMFISH_TABLE_CRC16 0x" in text
    if shutil.which("gcc"):
        src = tmp_path / "use.c"
        src.write_text('#include "table.h"\nint main(void){return symfish_table[0][0] == 0;}\n')
        subprocess.run(["gcc", "-fsyntax-only", "-Wall", str(src)], check=True, cwd=tmp_path)


def test_same_options_give_the_same_bytes(tmp_path):
    for fmt in ("csv", "json", "h"):
        (rc1, a), (rc2, b) = _export(tmp_path, f"a.{fmt}"), _export(tmp_path, f"b.{fmt}")
        assert rc1 == rc2 == 0
        assert a.read_bytes() == b.read_bytes()


def test_default_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["export", *PAPER, "--format", "json"]) == 0
    assert (tmp_path / "paper_fish-lh-cubic.json").exists()


def test_failed_servo_check_is_refused_and_nothing_written(tmp_path, capsys):
    rc, path = _export(tmp_path, "big.csv", "--c3", "1.5")
    assert rc == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "fails the servo check; nothing written" in err and "joint tail_yaw" in err
    assert not path.exists()


def test_clip_writes_and_counts(tmp_path, capsys):
    rc, path = _export(tmp_path, "big.csv", "--c3", "1.5", "--method", "closed-form", "--clip")
    assert rc == 0
    out = capsys.readouterr().out
    n = read_table(path).metadata["clipped_samples"]
    assert n > 0 and f"clipped {n} sample(s)" in out
    assert "warning: the gait fails the servo check; exported anyway because of clip" in out


def _narrow_model(tmp_path):
    """The paper fish with pulse limits 1400..1600 µs: the paper wave's tail exceeds them."""
    toml = (Path(models_init).parent / "paper_fish.toml").read_text()
    toml = toml.replace("min_us = 900", "min_us = 1400")
    path = tmp_path / "narrow_fish.toml"
    path.write_text(toml.replace("max_us = 2100", "max_us = 1600"))
    return str(path)


def test_setpoint_outside_pulse_limits_is_refused(tmp_path, capsys):
    model = _narrow_model(tmp_path)
    path = tmp_path / "narrow.csv"
    args = ["export", model, "--c3", "0.346", "--gait-rate", "200", "--out", str(path)]
    assert main(args) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "outside the joint or servo limits" in err and "pulse within [1400, 1600]" in err
    assert not path.exists()
    assert main([*args, "--clip"]) == 0
    assert "clipped" in capsys.readouterr().out and path.exists()


def test_unplayable_header_is_refused_at_export_with_the_reason(tmp_path, capsys):
    """Issue 11: --rate 30 --format h succeeded and the firmware build then hit #error."""
    rc, path = _export(tmp_path, "slow.h", "--rate", "30", "--format", "h")
    err = capsys.readouterr().err
    assert rc == 2 and not path.exists()
    assert "no symfish board can play this table" in err and "40..100" in err
    rc, csv = _export(tmp_path, "slow.csv", "--rate", "30")  # CSV: a one-line note
    out = capsys.readouterr().out
    assert rc == 0 and csv.exists() and "note: no symfish board can take this table" in out


def test_three_joint_header_for_the_uno_names_the_mega(tmp_path, capsys):
    args = ["export", "fish_4link", "--gait-rate", "200", "--format", "h"]
    assert main([*args, "--mcu", "uno", "--out", str(tmp_path / "uno.h")]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "the Uno (atmega328p) cannot play this table (it would fit the Mega" in err
    assert "joints = 3: at most 2" in err and not (tmp_path / "uno.h").exists()
    assert main([*args, "--out", str(tmp_path / "any.h")]) == 0
    assert "plays on the Mega (atmega2560): symfish flash" in capsys.readouterr().out
