"""`symfish export-model` and `symfish import-model`: files, summaries, clear errors."""

from __future__ import annotations

from pathlib import Path

from symfish.cli import main
from symfish.interop.mjcf import mjcf_text
from symfish.interop.urdf import urdf_text
from symfish.model import load_model

ARM = Path(__file__).parent.parent / "data" / "urdf" / "arm_not_dh.urdf"


def test_export_model_writes_urdf_and_mjcf(tmp_path, capsys):
    assert main(["export-model", "paper_fish", "--out", str(tmp_path / "f.urdf")]) == 0
    assert "attach a planar (x, y, yaw) root joint to 'head'" in capsys.readouterr().out
    assert (tmp_path / "f.urdf").read_text() == urdf_text(load_model("paper_fish"))
    assert main(["export-model", "fish_4link", "--out", str(tmp_path / "f.xml")]) == 0  # suffix → MJCF
    assert (tmp_path / "f.xml").read_text() == mjcf_text(load_model("fish_4link"))
    assert main(["export-model", "fish_4link", "--format", "urdf", "--out", str(tmp_path / "g.xml")]) == 0
    assert (tmp_path / "g.xml").read_text().startswith('<?xml version="1.0"?>\n<robot')


def test_export_model_bad_model_is_a_one_line_error(tmp_path, capsys):
    assert main(["export-model", "no_such_fish", "--out", str(tmp_path / "f.urdf")]) == 2
    assert "no bundled model 'no_such_fish'" in capsys.readouterr().err
    assert not (tmp_path / "f.urdf").exists()


def test_import_model_writes_a_loadable_model_and_lists_assumptions(tmp_path, capsys):
    out = tmp_path / "arm.toml"
    assert main(["import-model", str(ARM), "--out", str(out), "--base", "6dof"]) == 0
    printed = capsys.readouterr().out
    assert "4 links, 3 revolute joints, base 6dof" in printed
    assert "base coordinates: DH frame 0" in printed and "assumed (" in printed
    assert "link 'upper': length_m = joint-to-joint distance" in printed and "volume_m3 = mass / density" in printed
    model = load_model(out)
    assert model.base == "6dof" and model.n_joints == 3


def test_import_model_unsupported_joint_keeps_the_old_file(tmp_path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_text(ARM.read_text().replace('name="j2" type="revolute"', 'name="j2" type="continuous"'))
    out = tmp_path / "arm.toml"
    out.write_text("old")
    assert main(["import-model", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "joint 'j2'.type" in err and "continuous" in err and str(bad) in err
    assert out.read_text() == "old"
