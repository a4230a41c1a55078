"""The `symfish derive` verb: summary, inspection, C export, errors without tracebacks."""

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
