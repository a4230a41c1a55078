"""One path per job: export = gait_table, one default wave, swim takes the wave options,
the model spelled the same way on every verb, `symfish families`, demo --model everywhere."""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import pytest

from symfish.cli import main
from symfish.demo import pipeline as demo
from symfish.export import gait_table, read_table, write_table
from symfish.gait import GaitOptions
from symfish.infra.errors import SimulationError, SolverError
from symfish.model import load_model
from symfish.optimize import load_scenario
from symfish.studies import SweepSpec
from symfish.waves import DEFAULT_WAVE, families, wave_for

USER_FISH = Path(__file__).resolve().parents[1] / "data" / "four_joint_fish.toml"


def test_export_writes_exactly_the_library_gait_table(tmp_path):
    path = tmp_path / "cli.json"
    assert main(["export", "paper_fish", "--gait-rate", "200", "--out", str(path)]) == 0
    model = load_model("paper_fish")
    gt = gait_table(model, wave_for(model.body_length_m), options=GaitOptions(rate_hz=200.0))
    assert path.read_bytes() == write_table(gt.table, tmp_path / "lib.json").read_bytes()
    meta = read_table(path).metadata
    assert meta["wave"]["parameters"]["c3"] == DEFAULT_WAVE.params["c3"] == 0.346
    assert meta["servo_check"]["kind"].startswith("tethered") and meta["servo_check"]["passed"]


def test_one_default_wave_for_gait_export_swim_and_sweep(capsys):
    assert DEFAULT_WAVE.family == "lh-cubic"
    spec = SweepSpec()
    assert spec.family == DEFAULT_WAVE.family and dict(spec.params)["c3"] == 0.346
    assert spec.tail_amplitude_L is None  # swept as given, not rescaled
    with pytest.raises(SystemExit):
        main(["swim", "--help"])
    text = capsys.readouterr().out
    for option in ("--c1", "--c3", "--param", "--wavelength", "--wave"):
        assert option in text  # the wave options of gait/export


def _captured(monkeypatch, target: str, argv: list[str]) -> dict:
    seen = {}

    def capture(*args, **kwargs):
        seen.update(kwargs)
        raise SimulationError("stopped by the test")

    monkeypatch.setattr(target, capture)  # the library function the verb imports when it runs
    assert main(argv) == 2
    return seen


def test_the_library_swims_the_default_wave_the_cli_swims(tmp_path, monkeypatch):
    """``SwimWave()`` / ``run_p2p()`` swim what ``symfish swim`` / ``symfish p2p`` swim by default."""
    from symfish.studies import run_p2p
    from symfish.studies.free_swim import swim_wave
    from symfish.studies.p2p import P2P_WAVE, p2p_families
    from symfish.swim import SwimWave, wave_params

    model = load_model("paper_fish")
    swim = _captured(monkeypatch, "symfish.studies.free_swim.run_swim", ["swim", "--out", str(tmp_path)])
    cli = wave_params(model, swim_wave(swim["wave"], swim["tail_amplitude_L"]))
    library = wave_params(model, SwimWave())
    assert cli.tolist() == library.tolist()
    k = 2 * math.pi / (DEFAULT_WAVE.wavelength_L * model.body_length_m)
    assert library.tolist() == [0.002, 0.00835, 0.346, k, 1.1, 1.0]  # DEFAULT_WAVE, gain 1

    p2p = _captured(monkeypatch, "symfish.studies.p2p.run_p2p", ["p2p", "--out", str(tmp_path)])
    default = inspect.signature(run_p2p).parameters["wave"].default
    assert default is P2P_WAVE and p2p["wave"] == P2P_WAVE
    for family in p2p_families():  # each family at the study's frequency, wavelength and amplitude
        one = [
            wave_params(model, SwimWave(family, w.f_hz, w.wavelength_L, w.tail_amplitude_L))
            for w in (p2p["wave"], default)
        ]
        assert one[0].tolist() == one[1].tolist()


def test_swim_swims_the_wave_the_options_name(tmp_path, capsys):
    args = ["swim", "--c3", "0.2", "--f", "1.3", "--duration", "1", "--dt", "0.002", "--out", str(tmp_path)]
    assert main(args) == 0
    assert "lh-cubic(c1=0.002, c2=0.00835, c3=0.2, k=14.6975, f=1.3)" in capsys.readouterr().out


def test_swim_rejects_a_parameter_the_family_does_not_have(tmp_path, capsys):
    assert main(["swim", "--wave", "lh-quadratic", "--c3", "0.3", "--out", str(tmp_path)]) == 2
    assert "c3 = 0.3: unknown parameter" in capsys.readouterr().err.replace("\n", " ")


def test_model_is_taken_the_same_way_everywhere(tmp_path, capsys):
    assert main(["gait", "--model", "paper_fish", "--rate", "200", "--out", str(tmp_path)]) == 0
    by_option = capsys.readouterr().out
    assert main(["gait", "paper_fish", "--rate", "200", "--out", str(tmp_path)]) == 0
    assert "paper_fish: lh-cubic(" in by_option and "paper_fish: lh-cubic(" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["gait", "paper_fish", "--model", "fish_4link"])
    assert exc.value.code == 2 and "two models given" in capsys.readouterr().err


def test_families_lists_every_family_with_its_parameters(capsys):
    assert main(["families"]) == 0
    text = capsys.readouterr().out
    lines = {line.split()[0]: line for line in text.splitlines() if line.strip()}
    for name in families():
        if "*" not in name:
            assert name in lines
    assert "c3=0.346" in lines["lh-cubic"] and "(default wave)" in lines["lh-cubic"]
    assert main(["families", "dirichlet"]) == 0
    one = capsys.readouterr().out
    assert "N" in one and "integer" in one
    assert main(["families", "nope"]) == 2


def test_demo_model_is_used_by_every_stage(tmp_path, monkeypatch, capsys):
    """A 4-joint user fish: the gait stage runs for real, the heavy stages record their model."""
    seen = {}

    def p2p(families, out, *, model, **kw):
        seen["p2p"] = model
        raise SimulationError("stopped by the test")

    def sweep(f, lam, out, *, spec, **kw):
        seen["ore"] = spec.model
        raise SimulationError("stopped by the test")

    def optimize(scenario, out, **kw):
        seen["optimize"] = load_scenario(scenario).model
        raise SolverError("stopped by the test")

    monkeypatch.setattr("symfish.studies.p2p.run_p2p", p2p)  # the stages import these when they run
    monkeypatch.setattr("symfish.studies.ore.run_sweep", sweep)
    monkeypatch.setattr("symfish.optimize.run.run_optimize", optimize)
    monkeypatch.setattr(demo, "STAGES", [demo.stage_gait, demo.stage_p2p, demo.stage_ore, demo.stage_optimize])
    assert main(["demo", "--quick", "--model", str(USER_FISH), "--out", str(tmp_path)]) == 1
    table = read_table(tmp_path / "four_joint_fish-lh-cubic.json")
    assert table.joint_names == ("yaw1", "yaw2", "yaw3", "yaw4")
    assert not (tmp_path / "four_joint_fish-lh-cubic.h").exists()  # no board plays 4 joints
    assert seen["p2p"] == seen["ore"] == str(USER_FISH)
    optimised = seen["optimize"]
    assert optimised.name == "four_joint_fish" and optimised.n_joints == 4
    scenario = load_scenario(tmp_path / "optimize" / "scenario.toml")
    assert scenario.name == "four_joint_fish_paper_p2p"
    text = capsys.readouterr().out
    assert "5. waveform optimisation (paper_p2p.toml for four_joint_fish)" in text
    assert "no C header written: no symfish board can play this table" in text
    assert "stage_gait failed" not in text


def test_tables_leave_out_the_c_header_only_when_no_board_plays_them():
    from symfish.export import TABLE_FORMATS
    from symfish.export.gait_tables import playable_formats

    tables = {}
    for name in ("paper_fish", str(USER_FISH)):
        model = load_model(name)
        tables[name] = gait_table(model, wave_for(model.body_length_m), options=GaitOptions(rate_hz=200.0)).table
    assert playable_formats(tables["paper_fish"]) == (TABLE_FORMATS, [])
    formats, notes = playable_formats(tables[str(USER_FISH)])
    assert "h" not in formats and set(formats) == set(TABLE_FORMATS) - {"h"}
    assert len(notes) == 1 and "joints = 4" in notes[0] and "Mega" in notes[0]


def test_help_texts_cite_no_document_outside_the_repository(capsys):
    from symfish.cli import VERBS

    root = Path(__file__).resolve().parents[2]
    for verb in ["--help", *VERBS]:  # `symfish --help` lists each verb's one-line help
        with pytest.raises(SystemExit):
            main([verb] if verb == "--help" else [verb, "--help"])
        text = capsys.readouterr().out
        for doc in ("SPEC", "ARCHITECTURE", "STYLE.md"):
            if doc in text:
                assert list(root.glob(f"**/{doc}*")), f"`symfish {verb} --help` cites {doc}"


def test_long_steps_print_plain_progress_lines_off_a_terminal(tmp_path, capsys):
    assert main(["gait", "paper_fish", "--rate", "200", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "gait of paper_fish (lh-cubic), torques and servo check …" in text
    assert "gait of paper_fish (lh-cubic), torques and servo check: done in " in text
