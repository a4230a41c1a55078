"""`symfish demo --model FISH`: stage 2 plays a wave the fish's servos can play, or the user's
``--wave``/``--param``/``--c3`` (the options of ``symfish gait``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from symfish.cli import demo as demo_cli
from symfish.cli import main
from symfish.demo import pipeline as demo
from symfish.export import read_table
from symfish.infra.errors import WaveError

TAPER5 = Path(__file__).resolve().parents[1] / "data" / "user-fish" / "taper5.toml"


def test_taper5_stage_2_passes_with_a_scaled_default(tmp_path, monkeypatch, capsys):
    """Regression: the default wave was too strong for taper5's servos and stage 2 failed."""
    monkeypatch.setattr(demo, "STAGES", [demo.stage_gait])
    assert main(["demo", "--quick", "--model", str(TAPER5), "--out", str(tmp_path)]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "stage_gait failed" not in text and "servo check (torque-speed envelope): PASSED" in text
    assert "amplitude (c1, c2, c3) scaled by" in text
    table = read_table(tmp_path / "taper5-lh-cubic.json")
    assert table.metadata["wave"]["parameters"]["c3"] < 0.346


def test_demo_takes_the_gait_verbs_wave_options(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(demo, "STAGES", [demo.stage_gait])
    args = [
        "demo",
        "--quick",
        "--model",
        str(TAPER5),
        "--out",
        str(tmp_path),
        "--c3",
        "0.12",
        "--f",
        "0.9",
        "--param",
        "c2=0.003",
    ]
    assert main(args) == 0
    params = read_table(tmp_path / "taper5-lh-cubic.json").metadata["wave"]["parameters"]
    assert params["c3"] == 0.12 and params["f"] == 0.9 and params["c2"] == 0.003
    assert "the wave given on the command line" in " ".join(capsys.readouterr().out.split())


def test_a_bad_param_is_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "never"
    with pytest.raises(WaveError, match="--param"):
        demo_cli.run(demo_args(out, "--param", "c3"))
    assert not out.exists()


def demo_args(out: Path, *extra: str):
    import argparse

    parser = argparse.ArgumentParser()
    demo_cli.add_parser(parser.add_subparsers())
    return parser.parse_args(["demo", "--out", str(out), *extra])
