"""``symfish animate`` on corrupted swim results ends in an ExportError, never a SciPy traceback.

The corpus files ``swim-corrupt-*.nc`` are corruptions of ``swim.nc`` (a
0.3 s swim of the paper fish) that raised, before the guard, ``LookupError``
(an attribute's encoding name), ``KeyError: b'unit'``, ``LinAlgError`` (a
link at 8e147 m) and ``IndexError`` from SciPy's reader or the drawing.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from symfish.cli import main
from symfish.infra.errors import ExportError
from symfish.infra.guard import LIMITS_MB
from symfish.infra.labelled import open_result
from symfish.studies.animate import animate_file

CORPUS = Path(__file__).parent.parent / "data" / "fuzz-corpus"
CORRUPT = sorted(CORPUS.glob("swim-corrupt-*.nc"))


def test_the_corpus_holds_the_cases() -> None:
    assert len(CORRUPT) == 4


@pytest.mark.parametrize("path", CORRUPT, ids=[p.stem for p in CORRUPT])
def test_a_corrupted_swim_is_an_export_error_naming_the_file(path: Path, tmp_path, capsys) -> None:
    with pytest.raises(ExportError) as err:
        animate_file(path, tmp_path / "x.gif", fps=2.0)
    assert str(path) in str(err.value)
    assert main(["animate", str(path), "--out", str(tmp_path / "y.gif")]) == 2
    assert "symfish animate:" in capsys.readouterr().err


def test_the_uncorrupted_swim_animates(tmp_path) -> None:
    anim = animate_file(CORPUS / "swim.nc", tmp_path / "x.gif", fps=10.0)
    assert anim.frames == 4 and anim.path.stat().st_size > 0


def test_a_far_link_names_the_variable_and_bound(tmp_path) -> None:
    with pytest.raises(ExportError) as err:
        animate_file(CORPUS / "swim-corrupt-6.nc", tmp_path / "x.gif", fps=2.0)
    assert "link_y" in str(err.value) and "[-10000, 10000] m" in str(err.value)


def test_a_result_over_its_size_limit_is_refused(monkeypatch) -> None:
    monkeypatch.setitem(LIMITS_MB, "result", 0.001)
    with pytest.raises(ExportError, match="too large"):
        open_result(CORPUS / "swim.nc")
