"""The `symfish derive` verb: summary, inspection, C export, errors without tracebacks."""

import pytest

from symfish.cli import main


def test_derive_prints_summary(capsys):
    assert main(["derive", "paper_fish"]) == 0
    out = capsys.readouterr().out
    assert "q = (x, y, psi, q1, q2)" in out
    assert "inverse_dynamics" in out


def test_show_entry_and_latex(capsys):
    assert main(["derive", "paper_fish", "--show", "D[3,4]", "--symbolic"]) == 0
    out = capsys.readouterr().out
    assert "D[3,4] =" in out and "m_2" in out and "operations" in out
    assert main(["derive", "paper_fish", "--show", "T_0_1", "--latex"]) == 0
    assert "\\cos" in capsys.readouterr().out


def test_codegen_writes_files(tmp_path, capsys):
    assert main(["derive", "fish_4link", "--codegen", str(tmp_path)]) == 0
    assert (tmp_path / "fish_4link" / "fish_4link.c").stat().st_size > 1000
    assert (tmp_path / "fish_4link" / "fish_4link.h").is_file()


def test_bad_inputs_exit_2_with_message(tmp_path, capsys):
    assert main(["derive", "no_such_model"]) == 2
    assert "no bundled model" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[model]\nname = 3\n")
    assert main(["derive", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "model.name" in err and str(bad) in err
    assert main(["derive", "paper_fish", "--show", "Q"]) == 2
    assert "cannot show" in capsys.readouterr().err


def test_check_against_golden_numbers(tmp_path, capsys):
    import json
    from pathlib import Path

    golden = Path(__file__).resolve().parents[1] / "data" / "golden" / "paper_fish.json"
    assert main(["derive", "paper_fish", "--check", str(golden)]) == 0
    assert "all agree" in capsys.readouterr().out
    doc = json.loads(golden.read_text())
    doc["numbers"]["D"][1][0][0] += 1e-3  # perturb one entry of state 1
    bad = tmp_path / "golden.json"
    bad.write_text(json.dumps(doc))
    assert main(["derive", "paper_fish", "--check", str(bad)]) == 1
    out = capsys.readouterr().out
    assert "D" in out and "state 1" in out


def test_latex_or_symbolic_without_show_is_an_error(capsys):
    """Issue 21: `derive --latex` without --show was ignored silently."""
    assert main(["derive", "paper_fish", "--latex"]) == 2
    err = capsys.readouterr().err
    assert "--latex" in err and "needs --show WHAT" in err
    assert main(["derive", "paper_fish", "--symbolic"]) == 2
    assert "--symbolic" in capsys.readouterr().err


def test_shown_entries_drop_the_coordinates_they_do_not_depend_on(capsys):
    """Issue 21: D[3,4] of a 6-DOF fish printed psi terms that cancel. The entry shown has no psi
    and equals the full entry at random states (psi included): the invariance is exact."""
    import numpy as np
    import sympy as sp

    from symfish.derive.dynamics import derive_dynamics
    from symfish.derive.inspect import _select, show
    from symfish.model import load_model

    assert main(["derive", "paper_fish_3d", "--show", "D[3,4]"]) == 0
    out = capsys.readouterr().out
    entry = out.split("\n# ")[0]
    assert "psi" not in entry and "x, y, z, psi set to 0" in out
    dyn = derive_dynamics(load_model("paper_fish_3d"))
    full = sp.sympify(_select(dyn, "D[3,4]"))
    shown = show(dyn, "D[3,4]").expr
    assert sp.count_ops(shown) < 0.7 * sp.count_ops(full)
    rng = np.random.default_rng(2)
    q = list(dyn.kin.q)
    for _ in range(3):
        point = {sp.Symbol(str(s)): float(v) for s, v in zip(q, rng.uniform(-np.pi, np.pi, len(q)), strict=True)}
        assert float(shown.subs(point)) == pytest.approx(float(full.subs(point)), rel=1e-12, abs=1e-15)
