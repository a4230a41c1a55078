"""The reader guard: size limits, nesting, physical bounds, no foreign errors or warnings.

Regression cases of issue 23 (each failed before the guard): a model TOML
nested 5 000 deep was a RecursionError in ``load_model`` and ``symfish
derive``; a URDF origin of 1e300 m was imported (with a NumPy overflow
warning); a 50 MB URDF was parsed for minutes instead of being refused.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from symfish.cli import main
from symfish.infra.errors import ModelError, SymfishError
from symfish.infra.guard import LIMIT_ENV, LIMITS_MB, check_depth, input_limit, read_input
from symfish.interop.urdf_import import import_urdf
from symfish.model import bundled_model_path, load_model

ARM = Path(__file__).parent.parent / "data" / "urdf" / "arm_not_dh.urdf"
PAPER = bundled_model_path("paper_fish").read_text(encoding="utf-8")


def _deep_model(tmp_path: Path, depth: int) -> Path:
    path = tmp_path / "deep.toml"
    path.write_text(PAPER + "\n[provenance]\nx = " + "[" * depth + "]" * depth + "\n", encoding="utf-8")
    return path


def test_a_deeply_nested_model_is_a_model_error_in_load_model_and_derive(tmp_path, capsys) -> None:
    path = _deep_model(tmp_path, 5000)
    with pytest.raises(ModelError, match="nested too deeply"):
        load_model(path)
    assert main(["derive", str(path)]) == 2
    err = capsys.readouterr().err
    assert "nested too deeply" in err and str(path) in err


def test_nesting_within_the_parser_but_past_the_limit_names_the_field(tmp_path) -> None:
    with pytest.raises(ModelError) as err:
        load_model(_deep_model(tmp_path, 40))
    assert err.value.problems[0].field.startswith("provenance.x[0][0]")
    assert "at most 32" in str(err.value)


def test_check_depth_counts_levels() -> None:
    check_depth({"a": [[1]]}, "f", ModelError, limit=3)
    with pytest.raises(ModelError, match="nested too deeply"):
        check_depth({"a": [[[1]]]}, "f", ModelError, limit=3)


def test_a_huge_urdf_origin_names_the_field_and_warns_nothing(tmp_path) -> None:
    path = tmp_path / "far.urdf"
    path.write_text(ARM.read_text().replace('xyz="0.11 0.023 -0.031"', 'xyz="1e300 0.023 -0.031"'))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ModelError) as err:
            import_urdf(path)
    message = str(err.value)
    assert "joint 'j1'.origin.xyz" in message and "1e300" in message and "[-100, 100] m" in message


def test_a_urdf_over_its_size_limit_is_refused_by_size_and_the_limit_can_be_raised(tmp_path, monkeypatch):
    monkeypatch.delenv(LIMIT_ENV, raising=False)
    mb = LIMITS_MB["URDF"]
    path = tmp_path / "big.urdf"
    text = ARM.read_text()
    comment = "<!-- " + "x" * int((mb + 1) * 1048576) + " -->\n"
    path.write_text(text.replace("<robot", comment + "<robot", 1))
    with pytest.raises(ModelError) as err:
        import_urdf(path)
    message = str(err.value)
    assert "too large" in message and f"at most {mb:g} MB" in message and LIMIT_ENV in message
    monkeypatch.setenv(LIMIT_ENV, str(2 * mb))
    assert import_urdf(path).model.joints == import_urdf(ARM).model.joints


def test_a_model_over_its_size_limit_is_refused(tmp_path, monkeypatch) -> None:
    monkeypatch.delenv(LIMIT_ENV, raising=False)
    path = tmp_path / "long.toml"
    path.write_text(PAPER.replace("[model]\n", "[model]\n# " + "y" * (5 * 1048576) + "\n", 1))
    with pytest.raises(ModelError, match="too large"):
        load_model(path)


def test_the_limit_variable_only_raises_and_must_be_a_number(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv(LIMIT_ENV, "0.001")
    assert input_limit("model") == int(LIMITS_MB["model"] * 1048576)
    monkeypatch.setenv(LIMIT_ENV, "lots")
    with pytest.raises(SymfishError, match=LIMIT_ENV):
        read_input(ARM, "URDF", ModelError)


def test_an_error_quoting_markup_like_text_is_printed_as_text(tmp_path, capsys) -> None:
    path = tmp_path / "m.toml"
    path.write_text(PAPER.replace('base = "planar"', 'base = "[/x]"'), encoding="utf-8")
    assert 'base = "[/x]"' in path.read_text()
    assert main(["derive", str(path)]) == 2  # was a rich MarkupError traceback
    assert "model.base = '[/x]'" in capsys.readouterr().err


@pytest.mark.parametrize("depth", [40, 100_000])
def test_a_deeply_nested_json_table_is_an_export_error(depth) -> None:
    from symfish.export.json_format import parse_json
    from symfish.infra.errors import ExportError

    with pytest.raises(ExportError, match="nested|recursion"):  # 100 000 deep was a RecursionError
        parse_json('{"metadata": ' + "[" * depth + "]" * depth + "}")
