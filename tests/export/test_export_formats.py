"""CSV / JSON / C-header writers: round trips, deterministic bytes, refusals."""

from __future__ import annotations

import binascii
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import symfish
from symfish.export import (
    SetpointTable,
    build_table,
    read_csv,
    read_json,
    read_table,
    render_table,
    table_to_c_header,
    write_table,
)
from symfish.infra.errors import ExportError
from symfish.model import FishModel
from tests.helpers.export import WAVE, gait_angles


def _same(a: SetpointTable, b: SetpointTable, angle_tol: float = 0.0) -> None:
    np.testing.assert_array_equal(a.pulses_us, b.pulses_us)
    assert (a.joint_names, a.rate_hz) == (b.joint_names, b.rate_hz)
    assert (a.min_us, a.max_us, a.neutral_us) == (b.min_us, b.max_us, b.neutral_us)
    assert a.metadata == b.metadata
    assert a.crc16 == b.crc16
    if a.angles_rad is None:
        assert b.angles_rad is None
    else:
        np.testing.assert_allclose(b.angles_rad, a.angles_rad, rtol=0, atol=angle_tol)


@pytest.mark.parametrize("suffix, tol", [(".csv", 5e-10), (".json", 0.0)])
def test_round_trip(table: SetpointTable, tmp_path: Path, suffix: str, tol: float) -> None:
    path = write_table(table, tmp_path / f"gait{suffix}")
    _same(table, read_table(path), tol)


def test_csv_without_angles_round_trips(table: SetpointTable, tmp_path: Path) -> None:
    bare = dataclasses.replace(table, angles_rad=None)
    _same(bare, read_csv(write_table(bare, tmp_path / "bare.csv")))


tables = st.builds(
    lambda j, n, rate, seed: SetpointTable(
        joint_names=tuple(f"j{k}" for k in range(j)),
        rate_hz=rate,
        pulses_us=np.random.default_rng(seed).integers(800, 2201, size=(n, j)),
        min_us=(800,) * j,
        max_us=(2200,) * j,
        neutral_us=(1500,) * j,
        metadata={"seed": seed},
    ),
    st.integers(1, 5),
    st.integers(1, 200),
    st.sampled_from([25.0, 50.0, 100.0, 333.0, 1000.0]),
    st.integers(0, 2**32 - 1),
)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tables)
def test_round_trip_random_tables(t: SetpointTable) -> None:
    from symfish.export.csv_format import parse_csv
    from symfish.export.json_format import parse_json

    _same(t, parse_csv(render_table(t, "csv")))
    _same(t, parse_json(render_table(t, "json")))


@pytest.mark.parametrize("fmt", ["csv", "json", "h"])
def test_same_table_same_bytes(paper_fish: FishModel, tmp_path: Path, fmt: str) -> None:
    a = build_table(paper_fish, gait_angles(), metadata={"wave": WAVE})
    b = build_table(paper_fish, gait_angles().copy(), metadata={"wave": dict(WAVE)})
    pa = write_table(a, tmp_path / f"a.{fmt}")
    pb = write_table(b, tmp_path / f"b.{fmt}")
    first = pa.read_bytes()
    write_table(a, pa)
    assert pa.read_bytes() == first == pb.read_bytes()


def test_csv_header_has_units_model_and_columns(table: SetpointTable) -> None:
    lines = render_table(table, "csv").splitlines()
    assert lines[0] == "# symfish setpoint table"
    head = "\n".join(lines[:14])
    for part in (
        "paper_fish (sha256 " + table.metadata["model"]["sha256"],
        "# wave: lh-cubic",
        "# rate_hz: 50.0",
        "(µs)",
        "(rad)",
        "(s)",
        f"# crc16: 0x{table.crc16:04x}",
    ):
        assert part in head
    assert lines[14] == "t_s,body_yaw_us,tail_yaw_us,body_yaw_rad,tail_yaw_rad"
    assert lines[15].startswith("0.000000,")
    assert lines[16].startswith("0.020000,")


def test_json_metadata(table: SetpointTable) -> None:
    text = render_table(table, "json")
    doc = json.loads(text)
    assert text == json.dumps(doc, sort_keys=True, separators=(",", ":")) + "\n"
    assert doc["model"]["name"] == "paper_fish" and len(doc["model"]["sha256"]) == 64
    assert doc["wave"] == WAVE
    assert doc["rate_hz"] == 50.0 and doc["symfish_version"] == symfish.__version__
    assert doc["joint_names"] == ["body_yaw", "tail_yaw"] and doc["length"] == 50
    assert doc["limits"] == {"min_us": [900, 900], "max_us": [2100, 2100], "neutral_us": [1500, 1500]}
    le = np.asarray(table.pulses_us, dtype="<u2").tobytes()
    assert doc["crc16"] == binascii.crc_hqx(le, 0) == table.crc16
    assert doc["samples_sha256"] == table.samples_sha256
    assert all(isinstance(v, int) for row in doc["samples"] for v in row)


def _out_of_limit(table: SetpointTable) -> SetpointTable:
    pulses = np.array(table.pulses_us)
    pulses[3, 1] = 2200
    return dataclasses.replace(table, pulses_us=pulses)


@pytest.mark.parametrize("suffix", [".csv", ".json", ".h"])
def test_writer_refuses_out_of_limit_and_writes_nothing(table: SetpointTable, tmp_path: Path, suffix: str) -> None:
    bad = _out_of_limit(table)
    fresh = tmp_path / f"new{suffix}"
    with pytest.raises(ExportError, match="outside the servo limits") as err:
        write_table(bad, fresh)
    assert "tail_yaw" in str(err.value) and "2200" in str(err.value)
    assert not fresh.exists()
    old = write_table(table, tmp_path / f"old{suffix}")
    before = old.read_bytes()
    with pytest.raises(ExportError):
        write_table(bad, old)
    assert old.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"old{suffix}"]


def test_non_integer_rate_refused_for_header_only(paper_fish: FishModel, tmp_path: Path) -> None:
    t = build_table(paper_fish, gait_angles(), 45.5)
    with pytest.raises(ExportError, match="a whole number of Hz in 40..100"):
        write_table(t, tmp_path / "t.h")
    assert not (tmp_path / "t.h").exists()
    assert read_json(write_table(t, tmp_path / "t.json")).rate_hz == 45.5


def test_format_choice(table: SetpointTable, tmp_path: Path) -> None:
    assert write_table(table, tmp_path / "x.txt", fmt="json").read_text().startswith("{")
    assert write_table(table, tmp_path / "x.H").read_text().startswith("/* symfish")
    with pytest.raises(ExportError, match="format"):
        write_table(table, tmp_path / "x.txt")
    with pytest.raises(ExportError, match="format"):
        write_table(table, tmp_path / "x.csv", fmt="xml")
    with pytest.raises(ExportError, match="write-only"):
        read_table(tmp_path / "x.H")


def test_edited_files_are_caught(table: SetpointTable, tmp_path: Path) -> None:
    csv = write_table(table, tmp_path / "t.csv")
    text = csv.read_text()
    csv.write_text(text.replace("\n0.020000,1", "\n0.020000,2", 1))
    with pytest.raises(ExportError, match="CRC-16 mismatch"):
        read_csv(csv)
    js = write_table(table, tmp_path / "t.json")
    doc = json.loads(js.read_text())
    doc["samples"][0][0] += 1
    js.write_text(json.dumps(doc))
    with pytest.raises(ExportError, match="crc16"):
        read_json(js)
    with pytest.raises(ExportError, match="cannot read"):
        read_json(tmp_path / "missing.json")
    (tmp_path / "junk.csv").write_text("hello\n")
    with pytest.raises(ExportError, match="title line"):
        read_csv(tmp_path / "junk.csv")


def test_unserialisable_metadata_refused(table: SetpointTable) -> None:
    bad = dataclasses.replace(table, metadata={"x": object()})
    with pytest.raises(ExportError, match="metadata"):
        render_table(bad, "json")
    nan = dataclasses.replace(table, metadata={"x": float("nan")})
    with pytest.raises(ExportError, match="metadata"):
        render_table(nan, "csv")


def test_header_matches_the_fixed_format(table: SetpointTable) -> None:
    lines = table_to_c_header(table).splitlines()
    sha16 = table.metadata["model"]["sha256"][:16]
    assert lines[:21] == [
        "/* symfish setpoint table \u2014 generated, do not edit */",
        f"/* model: paper_fish (sha256 {sha16}), wave: lh-cubic, 50 samples at 50 Hz */",
        "#ifndef SYMFISH_TABLE_H",
        "#define SYMFISH_TABLE_H",
        "#include <stdint.h>",
        "#ifdef __AVR__",
        "#include <avr/pgmspace.h>",
        "#else",
        "#ifndef PROGMEM",
        "#define PROGMEM",
        "#endif",
        "#endif",
        "#define SYMFISH_TABLE_JOINTS 2",
        "#define SYMFISH_TABLE_LENGTH 50",
        "#define SYMFISH_TABLE_RATE_HZ 50",
        f"#define SYMFISH_TABLE_CRC16 0x{table.crc16:04x}u",
        "static const uint16_t symfish_min_us[SYMFISH_TABLE_JOINTS] = {900, 900};",
        "static const uint16_t symfish_max_us[SYMFISH_TABLE_JOINTS] = {2100, 2100};",
        "static const uint16_t symfish_neutral_us[SYMFISH_TABLE_JOINTS] = {1500, 1500};",
        "static const uint16_t symfish_table[SYMFISH_TABLE_LENGTH][SYMFISH_TABLE_JOINTS] PROGMEM = {",
        "  {{{}, {}}},".format(*table.pulses_us[0]),
    ]
    assert lines[-2:] == ["};", "#endif"]
    assert len(lines) == 21 + 49 + 2


def test_header_comment_cannot_be_broken_by_metadata(table: SetpointTable) -> None:
    evil = dataclasses.replace(table, metadata={"wave": {"family": "x */ int y; /*\n"}})
    second = table_to_c_header(evil).splitlines()[1]
    assert second.count("*/") == 1 and second.endswith("*/")


def _strip_integrity(text: str) -> str:
    """An edited table: one µs value changed, the crc16 and samples_sha256 lines deleted."""
    text = text.replace("\n0.020000,1", "\n0.020000,2", 1)
    return "".join(
        line for line in text.splitlines(keepends=True) if not line.startswith(("# crc16:", "# samples_sha256:"))
    )


def test_csv_without_integrity_lines_is_refused(table: SetpointTable, tmp_path: Path) -> None:
    """Issue 11 defect 4: the edited table was read (and uploaded) without complaint."""
    csv = write_table(table, tmp_path / "t.csv")
    csv.write_text(_strip_integrity(csv.read_text()))
    with pytest.raises(ExportError, match="crc16") as info:
        read_csv(csv)
    assert str(csv) in str(info.value) and "allow_unverified" in str(info.value)
    with pytest.raises(ExportError, match="crc16"):
        read_table(csv)
    edited = read_table(csv, allow_unverified=True)  # only when the user says so
    assert edited.pulses_us[1, 0] != table.pulses_us[1, 0]
    only_sha = write_table(table, tmp_path / "sha.csv")
    only_sha.write_text(
        "".join(
            line for line in only_sha.read_text().splitlines(keepends=True) if not line.startswith("# samples_sha256:")
        )
    )
    with pytest.raises(ExportError, match="samples_sha256"):
        read_csv(only_sha)


def test_json_without_integrity_keys_needs_allow_unverified(table: SetpointTable, tmp_path: Path) -> None:
    js = write_table(table, tmp_path / "t.json")
    doc = json.loads(js.read_text())
    doc["samples"][1][0] += 1
    del doc["crc16"], doc["samples_sha256"]
    js.write_text(json.dumps(doc))
    with pytest.raises(ExportError, match="crc16"):
        read_json(js)
    assert read_table(js, allow_unverified=True).pulses_us[1, 0] == table.pulses_us[1, 0] + 1
    doc["crc16"] = table.crc16  # present and wrong is refused even then
    js.write_text(json.dumps(doc))
    with pytest.raises(ExportError, match="crc16"):
        read_table(js, allow_unverified=True)
