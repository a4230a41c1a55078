"""Bad model files: every problem is a ModelError naming the file and the field.

(These exercise :mod:`symfish.model`, the derivation's input; they sit with the
derivation tests because they guard what ``derive_dynamics`` may be given.)
The fuzz tests mutate the paper fish's TOML text and its parsed table at
random and require that nothing but a :class:`SymfishError` escapes.
"""

from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symfish.infra.errors import ModelError, SymfishError
from symfish.model import MAX_JOINTS, FishModel, load_model, parse_model
from tests.helpers.derive import chain_table, to_toml


def _write(tmp_path: Path, table_or_text: dict | str, name: str = "fish.toml") -> Path:
    path = tmp_path / name
    text = table_or_text if isinstance(table_or_text, str) else to_toml(table_or_text)
    path.write_text(text, encoding="utf-8")
    return path


def _load_error(tmp_path: Path, table_or_text: dict | str) -> tuple[ModelError, Path]:
    path = _write(tmp_path, table_or_text)
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert str(path) in str(info.value)
    return info.value, path


def _fields(error: ModelError) -> list[str]:
    return [p.field for p in error.problems]


def test_the_unmodified_paper_fish_loads(tmp_path: Path, paper_fish_table: dict) -> None:
    """Baseline for every mutation below: the serialised table itself is valid."""
    model = load_model(_write(tmp_path, paper_fish_table))
    assert isinstance(model, FishModel) and model.n_joints == 2


@pytest.mark.parametrize(
    ("delete", "field"),
    [
        (("links", 1, "mass_kg"), "links[1].mass_kg"),
        (("joints", 0, "a_m"), "joints[0].a_m"),
        (("joints", 1, "calibration", "neutral_us"), "joints[1].calibration.neutral_us"),
        (("water",), "water"),
        (("model", "name"), "model.name"),
        (("links", 2, "inertia_kg_m2"), "links[2].inertia_kg_m2"),
    ],
)
def test_missing_field_is_named(tmp_path: Path, paper_fish_table: dict, delete, field) -> None:
    table = copy.deepcopy(paper_fish_table)
    parent = table
    for key in delete[:-1]:
        parent = parent[key]
    del parent[delete[-1]]
    error, path = _load_error(tmp_path, table)
    assert field in _fields(error)
    assert f"{path}: {field} = None" in str(error)


def test_negative_mass_is_rejected(tmp_path: Path, paper_fish_table: dict) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["links"][0]["mass_kg"] = -0.45
    error, _ = _load_error(tmp_path, table)
    assert _fields(error) == ["links[0].mass_kg"]
    assert error.problems[0].value == -0.45
    assert "(0, 1000]" in error.problems[0].allowed


@pytest.mark.parametrize(("key", "value"), [("a_m", "-0.15 m"), ("d_m", True), ("alpha_rad", [0.0])])
def test_non_numeric_value_is_rejected(tmp_path: Path, paper_fish_table: dict, key, value) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["joints"][1][key] = value
    error, _ = _load_error(tmp_path, table)
    assert _fields(error) == [f"joints[1].{key}"]
    assert "must be a number" in str(error)


def test_wrong_unit_is_an_unknown_field(tmp_path: Path, paper_fish_table: dict) -> None:
    """``mass_g = 450`` instead of ``mass_kg = 0.45``: unknown field, and mass_kg missing."""
    table = copy.deepcopy(paper_fish_table)
    table["links"][0]["mass_g"] = 450.0
    del table["links"][0]["mass_kg"]
    error, _ = _load_error(tmp_path, table)
    assert sorted(_fields(error)) == ["links[0].mass_g", "links[0].mass_kg"]
    assert "unit suffix" in str(error)


def test_zero_links_and_joints(tmp_path: Path, paper_fish_table: dict) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["links"], table["joints"] = [], []
    text = to_toml(table)
    assert '"links" = []' in text and '"joints" = []' in text
    error, _ = _load_error(tmp_path, text)
    assert sorted(_fields(error)) == ["joints", "links"]
    assert "between 1 and" in str(error)


def test_links_must_outnumber_joints_by_one(tmp_path: Path, paper_fish_table: dict) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["links"].append(dict(table["links"][-1], name="extra"))
    error, _ = _load_error(tmp_path, table)
    assert _fields(error) == ["links"]
    assert "one more link than joints" in str(error)


@pytest.mark.parametrize(
    ("section", "index", "field"), [("links", 2, "links[2].name"), ("joints", 1, "joints[1].name")]
)
def test_duplicated_names(tmp_path: Path, paper_fish_table: dict, section, index, field) -> None:
    table = copy.deepcopy(paper_fish_table)
    table[section][index]["name"] = table[section][0]["name"]
    error, _ = _load_error(tmp_path, table)
    assert _fields(error) == [field]
    assert "unique" in str(error)


def test_more_joints_than_max_joints(tmp_path: Path) -> None:
    table = chain_table(MAX_JOINTS + 1)
    error, _ = _load_error(tmp_path, table)
    assert set(_fields(error)) == {"links", "joints"}
    assert f"between 1 and {MAX_JOINTS} entries" in str(error)


def test_max_joints_itself_is_accepted() -> None:
    assert parse_model(chain_table(MAX_JOINTS)).n_joints == MAX_JOINTS


@pytest.mark.parametrize(
    "inertia",
    [
        [1e-4, 1e-4, 5e-4, 0.0, 0.0, 0.0],  # violates the triangle inequality
        [1e-4, 1e-4, 1e-4, 2e-4, 0.0, 0.0],  # indefinite (Ixy too large)
        [-1e-4, 8e-4, 8e-4, 0.0, 0.0, 0.0],  # negative moment
    ],
)
def test_non_positive_definite_inertia(tmp_path: Path, paper_fish_table: dict, inertia) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["links"][1]["inertia_kg_m2"] = inertia
    error, _ = _load_error(tmp_path, table)
    assert _fields(error) == ["links[1].inertia_kg_m2"]
    assert "positive definite" in str(error)


def test_invalid_toml(tmp_path: Path, paper_fish_text: str) -> None:
    text = paper_fish_text.replace('name = "head"', 'name = "head', 1)
    error, _ = _load_error(tmp_path, text)
    assert "not a valid TOML file" in str(error)


def test_not_utf8(tmp_path: Path, paper_fish_text: str) -> None:
    path = tmp_path / "fish.toml"
    path.write_bytes(paper_fish_text.encode("utf-8").replace(b"head", b"h\xffad", 1))
    with pytest.raises(ModelError, match="not a valid TOML file"):
        load_model(path)


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere" / "fish.toml"
    with pytest.raises(ModelError, match="cannot read model file") as info:
        load_model(path)
    assert str(path) in str(info.value)


def test_unknown_bundled_model() -> None:
    with pytest.raises(ModelError, match="no bundled model 'salmon'"):
        load_model("salmon")


def test_all_problems_are_reported_at_once(tmp_path: Path, paper_fish_table: dict) -> None:
    """Three independent mistakes give one ModelError with exactly three problems."""
    table = copy.deepcopy(paper_fish_table)
    table["links"][0]["mass_kg"] = -1.0
    table["joints"][1]["a_m"] = "far"
    table["model"]["base"] = "3d"
    error, path = _load_error(tmp_path, table)
    assert sorted(_fields(error)) == ["joints[1].a_m", "links[0].mass_kg", "model.base"]
    assert "3 problem(s)" in str(error)
    assert all(p.file == str(path) for p in error.problems)
    assert str(error).count(f"  - {path}: ") == 3


def test_integer_beyond_float_range_is_a_model_error(tmp_path: Path, paper_fish_text: str) -> None:
    text = paper_fish_text.replace("mass_kg = 0.45", "mass_kg = 1" + "0" * 400, 1)
    error, _ = _load_error(tmp_path, text)
    assert _fields(error) == ["links[0].mass_kg"]


def test_one_bad_inertia_is_one_problem(tmp_path: Path, paper_fish_table: dict) -> None:
    table = copy.deepcopy(paper_fish_table)
    table["links"][0]["inertia_kg_m2"] = [1e-4, 8e-4, 8e-4, 0.0, 0.0, "zero"]
    error, _ = _load_error(tmp_path, table)
    assert len(error.problems) == 1


# --- fuzzing ----------------------------------------------------------------------------

FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Integers beyond the float range included: TOML integers are unbounded.
_SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**400), 10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, math.nan, math.inf, 2**63, -(2**63)]),
    st.text(max_size=12),
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=8,
)


def _paths(node, prefix=()):
    """Every (container, key) path into a nested table."""
    if isinstance(node, dict):
        items = node.items()
    else:
        items = enumerate(node) if isinstance(node, list) else ()
    for key, value in items:
        yield prefix + (key,)
        yield from _paths(value, prefix + (key,))


def _loads_or_model_error(call) -> None:
    try:
        result = call()
    except SymfishError:
        return
    assert isinstance(result, FishModel)


@FUZZ
@given(data=st.data())
def test_fuzz_parsed_table(paper_fish_table: dict, data) -> None:
    table = copy.deepcopy(paper_fish_table)
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        paths = list(_paths(table))
        if not paths:
            break
        path = data.draw(st.sampled_from(paths), label="path")
        parent = table
        for key in path[:-1]:
            parent = parent[key]
        action = data.draw(st.sampled_from(["delete", "replace", "add"]), label="action")
        if action == "delete":
            del parent[path[-1]]
        elif action == "replace":
            parent[path[-1]] = data.draw(_VALUES, label="value")
        elif isinstance(parent, dict):
            parent[data.draw(st.text(max_size=10), label="new key")] = data.draw(_VALUES)
    _loads_or_model_error(lambda: parse_model(table, "fuzz.toml"))


_TOKENS = st.sampled_from(
    [
        "nan",
        "inf",
        "-inf",
        "-1",
        "0",
        "1e400",
        "1" + "0" * 300,
        '"x"',
        "[]",
        "[1, 2]",
        "true",
        "{}",
        "{a = 1}",
        "=",
        "[",
        "]]",
        "[[links]]",
        "[[joints]]",
        "[servos.X]",
        "\n",
        '"',
        "#",
    ]
)


@FUZZ
@given(data=st.data())
def test_fuzz_toml_text(paper_fish_text: str, data) -> None:
    lines = paper_fish_text.splitlines()
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        i = data.draw(st.integers(0, len(lines) - 1), label="line")
        actions = st.sampled_from(["delete", "duplicate", "value", "splice"])
        action = data.draw(actions, label="action")
        if action == "delete" and len(lines) > 1:
            del lines[i]
        elif action == "duplicate":
            lines.insert(i, lines[i])
        elif action == "value" and "=" in lines[i]:
            lines[i] = lines[i].split("=", 1)[0] + "= " + data.draw(_TOKENS, label="token")
        else:
            cut = data.draw(st.integers(0, len(lines[i])), label="cut")
            insert = data.draw(st.one_of(_TOKENS, st.text(max_size=6)), label="insert")
            lines[i] = lines[i][:cut] + insert + lines[i][cut:]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.toml"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogatepass")
        _loads_or_model_error(lambda: load_model(path))


def test_huge_inertia_is_a_model_error_not_an_overflow(tmp_path) -> None:
    """Float ``**`` overflows on 1e300; the positive-definiteness check must still report the field."""
    text = (Path(__file__).resolve().parents[2] / "symfish" / "models" / "paper_fish.toml").read_text()
    bad = tmp_path / "huge.toml"
    bad.write_text(
        text.replace(
            "inertia_kg_m2 = [1.2e-4, 8.0e-4, 8.0e-4, 0.0, 0.0, 0.0]",
            "inertia_kg_m2 = [1.2e-4, 8.0e-4, 8.0e-4, 1e300, 0.0, 0.0]",
            1,
        )
    )
    with pytest.raises(ModelError, match=r"links\[0\]\.inertia_kg_m2"):
        load_model(bad)
