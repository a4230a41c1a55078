"""Fuzz suite (issue 23 item 2): mutated bundled files of every format end in a SymfishError or a
valid result, and no numeric warning reaches the caller.

Formats: model TOML (the bundled models, mutated as documents and as bytes), scenario TOML,
URDF (attributes and elements, bytes), marker CSV (cells, rows, bytes), setpoint tables (CSV,
JSON, C header), NetCDF swim results (through ``animate``). Each test is bounded by its case
count (``max_examples``, derandomised: the same cases every run) and its input size (the
bundled file plus a few hundred bytes); there is no per-case deadline. The corpus of cases
found earlier, ``tests/data/fuzz-corpus/``, runs first.
"""

from __future__ import annotations

import copy
import math
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symfish.data import data_path
from symfish.export.c_header import read_c_header, table_to_c_header
from symfish.export.csv_format import read_csv, table_to_csv
from symfish.export.json_format import read_json, table_to_json
from symfish.export.table import SetpointTable
from symfish.interop.urdf_import import import_urdf
from symfish.markers import parse_scale, read_markers
from symfish.markers.layout import check_layout
from symfish.model import FishModel, bundled_model_path, bundled_models, load_model, parse_model
from symfish.optimize.scenario import load_scenario
from symfish.studies.animate import animate_file
from tests.helpers.fuzz import LEAVES, ends_in_symfish_error_or, mutated_bytes, mutated_document, toml_text

TESTS = Path(__file__).parent.parent
CORPUS = TESTS / "data" / "fuzz-corpus"
ARM = TESTS / "data" / "urdf" / "arm_not_dh.urdf"
OCP = TESTS.parent / "ocp"
SRL = load_model("srl_tendon_fish")
SCALE = parse_scale("0,1=0.142")

MODELS = {name: bundled_model_path(name).read_bytes() for name in bundled_models()}
SCENARIOS = {p.name: p.read_bytes() for p in sorted(OCP.glob("*.toml")) if b'model = "models/' not in p.read_bytes()}
MARKERS = np.loadtxt(data_path("fishsim/markers_f1_00.csv"), delimiter=",")[:80]  # 80 frames × 9 markers


def _settings(n: int):
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


def _scratch(name: str, data: bytes | str) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="symfish-fuzz-"))
    path = folder / name
    path.write_bytes(data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data)
    return path


# -- model TOML ----------------------------------------------------------------------------------


def _valid_model(m: FishModel) -> None:
    assert isinstance(m, FishModel)
    assert math.isfinite(m.total_mass_kg) and math.isfinite(m.body_length_m) and m.n_joints >= 1


@_settings(150)
@given(st.data())
def test_model_documents(data) -> None:
    name = data.draw(st.sampled_from(sorted(MODELS)))
    doc = data.draw(mutated_document(tomllib.loads(MODELS[name].decode())))
    ends_in_symfish_error_or(lambda: parse_model(doc, name), _valid_model)
    ends_in_symfish_error_or(lambda: load_model(_scratch("m.toml", toml_text(doc))), _valid_model)


@_settings(100)
@given(st.data())
def test_model_bytes(data) -> None:
    name = data.draw(st.sampled_from(sorted(MODELS)))
    raw = data.draw(mutated_bytes(MODELS[name]))
    ends_in_symfish_error_or(lambda: load_model(_scratch("m.toml", raw)), _valid_model)


# -- scenario TOML -------------------------------------------------------------------------------


def _valid_scenario(sc) -> None:
    assert sc.model is not None and all(math.isfinite(v) for v in sc.start_m)


@_settings(60)
@given(st.data())
def test_scenario_documents_and_bytes(data) -> None:
    name = data.draw(st.sampled_from(sorted(SCENARIOS)))
    if data.draw(st.booleans()):
        text: bytes | str = toml_text(data.draw(mutated_document(tomllib.loads(SCENARIOS[name].decode()))))
    else:
        text = data.draw(mutated_bytes(SCENARIOS[name]))
    ends_in_symfish_error_or(lambda: load_scenario(_scratch(name, text)), _valid_scenario)


# -- URDF ----------------------------------------------------------------------------------------

ATTRIBUTE_VALUES = st.one_of(
    st.sampled_from(
        [
            "nan",
            "inf",
            "-inf",
            "1e300",
            "-1e300",
            "-1",
            "0",
            "",
            "1e300 0 0",
            "0 0 0",
            "nan 0 0",
            "1 2",
            "é∂ƒ",
            "0x1p3",
            "revolute",
            "continuous",
            "fixed",
            "base",
        ]
    ),
    LEAVES.map(str),
)


@st.composite
def mutated_urdf(draw) -> str:
    root = ET.fromstring(ARM.read_text())
    for _ in range(draw(st.integers(1, 3))):
        pairs = [(el, k) for el in root.iter() for k in el.attrib]
        el, key = draw(st.sampled_from(pairs))
        kind = draw(st.sampled_from(["value", "value", "value", "drop-attr", "drop-element", "copy", "nest"]))
        parents = {child: parent for parent in root.iter() for child in parent}
        if kind == "value":
            el.set(key, draw(ATTRIBUTE_VALUES))
        elif kind == "drop-attr":
            del el.attrib[key]
        elif el in parents and kind == "drop-element":
            parents[el].remove(el)
        elif el in parents and kind == "copy":
            parents[el].append(copy.deepcopy(el))
        elif el in parents:
            outer = inner = ET.Element("wrap")
            for _ in range(draw(st.sampled_from([2, 50, 500]))):
                nxt = ET.SubElement(inner, "wrap")
                inner = nxt
            parents[el].remove(el)
            inner.append(el)
            parents[el].append(outer)
    return ET.tostring(root, encoding="unicode")


def _valid_import(imported) -> None:
    _valid_model(imported.model)


@_settings(100)
@given(mutated_urdf())
def test_urdf_elements_and_attributes(text: str) -> None:
    ends_in_symfish_error_or(lambda: import_urdf(_scratch("r.urdf", text)), _valid_import)


@_settings(80)
@given(mutated_bytes(ARM.read_bytes()))
def test_urdf_bytes(raw: bytes) -> None:
    ends_in_symfish_error_or(lambda: import_urdf(_scratch("r.urdf", raw)), _valid_import)


# -- marker CSV ----------------------------------------------------------------------------------

CELLS = st.sampled_from(
    ["nan", "NaN", "inf", "-inf", "1e300", "-1e300", "", "abc", "é", "0x10", "1,2", "1e-300", "-0", " 5 "]
)


@st.composite
def mutated_markers(draw) -> str:
    rows = [[f"{v:.6g}" for v in row] for row in MARKERS]
    for _ in range(draw(st.integers(1, 4))):
        r, c = draw(st.integers(0, len(rows) - 1)), draw(st.integers(0, len(rows[0]) - 1))
        kind = draw(
            st.sampled_from(
                ["cell", "cell", "cell", "repeat-row", "drop-row", "drop-column", "swap-markers", "huge-jump"]
            )
        )
        if kind == "cell":
            rows[r][c] = draw(CELLS)
        elif kind == "repeat-row":
            rows.insert(r, list(rows[r]))
        elif kind == "drop-row":
            del rows[r]
        elif kind == "drop-column":
            rows = [row[:c] + row[c + 1 :] for row in rows]
        elif kind == "swap-markers":
            k = c // 2 * 2
            rows = [row[:k] + row[k + 2 : k + 4] + row[k : k + 2] + row[k + 4 :] for row in rows]
        else:
            rows[r][c] = str(float(rows[r][c]) + 1e4) if rows[r][c] not in ("", "abc") else rows[r][c]
        if not rows or not rows[0]:
            break
    return "\n".join(",".join(row) for row in rows) + "\n"


def _valid_recording(rec) -> None:
    assert np.isfinite(rec.xy).all() and rec.n_frames >= 60
    ends_in_symfish_error_or(lambda: check_layout(rec, SRL.markers), lambda rms: math.isfinite(rms))


@_settings(80)
@given(mutated_markers(), st.booleans())
def test_marker_cells_and_rows(text: str, repair: bool) -> None:
    path = _scratch("m.csv", text)
    ends_in_symfish_error_or(lambda: read_markers(path, 60.0, SCALE, repair=repair), _valid_recording)


@_settings(60)
@given(mutated_bytes("\n".join(",".join(f"{v:.6g}" for v in r) for r in MARKERS).encode()), st.booleans())
def test_marker_bytes(raw: bytes, repair: bool) -> None:
    path = _scratch("m.csv", raw)
    ends_in_symfish_error_or(lambda: read_markers(path, 60.0, SCALE, repair=repair), _valid_recording)


# -- setpoint tables -----------------------------------------------------------------------------


def _table() -> SetpointTable:
    phase = 2 * np.pi * np.arange(20) / 20
    pulses = np.rint(1500 + np.stack([300 * np.sin(phase), 250 * np.sin(phase - 0.8)], axis=1)).astype(np.int64)
    return SetpointTable(("j1", "j2"), 50.0, pulses, (900, 900), (2100, 2100), (1500, 1500), metadata={"model": "fuzz"})


TABLE = _table()
TABLE_FILES = {
    "t.csv": (table_to_csv(TABLE), read_csv),
    "t.json": (table_to_json(TABLE), read_json),
    "t.h": (table_to_c_header(TABLE), read_c_header),
}


def _valid_table(table: SetpointTable) -> None:
    assert isinstance(table, SetpointTable)
    assert np.isfinite(np.asarray(table.pulses_us, dtype=float)).all() and math.isfinite(table.rate_hz)


@_settings(120)
@given(st.sampled_from(sorted(TABLE_FILES)), st.data())
def test_table_bytes(name: str, data) -> None:
    text, read = TABLE_FILES[name]
    raw = data.draw(mutated_bytes(text.encode()))
    ends_in_symfish_error_or(lambda: read(_scratch(name, raw)), _valid_table)


@_settings(60)
@given(mutated_document(__import__("json").loads(TABLE_FILES["t.json"][0])))
def test_table_json_documents(doc) -> None:
    import json

    text = json.dumps(doc, allow_nan=True, ensure_ascii=False)
    ends_in_symfish_error_or(lambda: read_json(_scratch("t.json", text)), _valid_table)


# -- NetCDF results ------------------------------------------------------------------------------


@_settings(30)
@given(mutated_bytes((CORPUS / "swim.nc").read_bytes()))
def test_netcdf_bytes_through_animate(raw: bytes) -> None:
    path = _scratch("swim.nc", raw)
    ends_in_symfish_error_or(
        lambda: animate_file(path, path.with_suffix(".gif"), fps=2.0), lambda anim: anim.frames >= 1
    )


# -- the corpus ----------------------------------------------------------------------------------

CORPUS_FILES = sorted(p for p in CORPUS.iterdir() if p.suffix in (".nc", ".toml", ".urdf", ".csv", ".json"))
READERS = {
    ".nc": lambda p: animate_file(p, Path(tempfile.mkdtemp()) / "a.gif", fps=2.0),
    ".toml": load_model,
    ".urdf": import_urdf,
    ".csv": lambda p: read_markers(p, 60.0, SCALE),
    ".json": read_json,
}


@pytest.mark.parametrize("path", CORPUS_FILES, ids=[p.name for p in CORPUS_FILES])
def test_corpus(path: Path) -> None:
    """Every corpus case is refused (README there); only the seed ``swim.nc`` is valid."""
    outcome = ends_in_symfish_error_or(lambda: READERS[path.suffix](path), lambda out: None)
    assert outcome == ("valid" if path.name == "swim.nc" else "error")


def test_the_corpus_is_all_there() -> None:
    assert len(CORPUS_FILES) == 9
