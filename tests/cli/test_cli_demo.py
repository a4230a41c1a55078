"""`symfish demo --quick`: every stage writes its files; a failing stage is reported, not fatal."""

from __future__ import annotations

import io
import sys

import pytest

from symfish.cli import main
from symfish.demo import pipeline as demo
from symfish.infra.errors import SimulationError

FILES = [
    "poses.png",
    "codegen/paper_fish/paper_fish.c",
    "paper_fish-lh-cubic.csv",
    "paper_fish-lh-cubic.json",
    "paper_fish-lh-cubic.h",
    "gait/midline.png",
    "gait/joint_angles.png",
    "gait/torques.png",
    "p2p/p2p.csv",
    "p2p/p2p.png",
    "ore/ore.csv",
    "ore/ore_map.png",
    "ore/ore_lines.png",
    "p2p3d/p2p.csv",
    "p2p3d/p2p.png",
]


@pytest.fixture(scope="module")
def quick_demo(tmp_path_factory):
    """One quick demo run shared by the tests: (exit status, stdout, folder)."""
    out = tmp_path_factory.mktemp("demo")
    capture = pytest.MonkeyPatch()
    buffer = io.StringIO()
    capture.setattr(sys, "stdout", buffer)
    try:
        rc = main(["demo", "--out", str(out), "--quick"])
    finally:
        capture.undo()
    return rc, buffer.getvalue(), out


def test_demo_writes_every_stage(quick_demo):
    rc, text, out = quick_demo
    assert rc == 0, text
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    assert "#define SYMFISH_TABLE_LENGTH 46" in (out / "paper_fish-lh-cubic.h").read_text()
    assert (out / "paper_fish-lh-cubic.csv").read_text().startswith("# symfish setpoint table")
    assert "c3" in (out / "paper_fish-lh-cubic.json").read_text()
    from symfish.optimize import load_scenario

    solved = load_scenario(out / "optimize" / "scenario.toml")  # the quick settings, as solved
    assert (solved.steps_per_period, solved.limit_margin) == tuple(demo.QUICK_OPTIMIZE.values())
    assert (out / "optimize" / "paper_p2p_table.json").stat().st_size > 0  # its check passed: exported


def test_demo_prints_stage_headers_and_files(quick_demo):
    _, text, out = quick_demo
    for header in (
        "1. dynamics",
        "2. gait",
        "3. swimming: closed-loop point-to-point",
        "4. swimming: operating region",
        "7. 3-D manoeuvre: paper_fish_3d, 0.2 m deeper and 90° to the side",
        "paper_fish is planar: the bundled 6-DOF fish paper_fish_3d swims this stage",
    ):
        assert header in text
    assert "servo check (torque-speed envelope): PASSED" in text
    assert "coarse demo grid" in text and "demo finished" in text
    assert str(out / "ore" / "ore_map.png") in text


def test_failing_stage_is_reported_and_the_demo_goes_on(tmp_path, monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise SimulationError("p2p exploded on purpose")

    monkeypatch.setattr("symfish.studies.p2p.run_p2p", broken)  # the stage imports it when it runs
    monkeypatch.setattr(demo, "STAGES", [demo.stage_p2p, demo.stage_ore])
    assert main(["demo", "--out", str(tmp_path), "--quick"]) == 1
    text = capsys.readouterr().out
    assert "stage_p2p failed: p2p exploded on purpose" in text
    assert "1 failed stage(s)" in text
    assert (tmp_path / "ore" / "ore.csv").exists()


def test_demo_shows_the_calibration_stage(quick_demo):
    _, text, _ = quick_demo
    text = " ".join(text.split())
    assert "6. calibration against a real fish" in text
    assert "markers_f1_00.csv: 0.747 Hz" in text and "markers_f2_25.csv: 1.663 Hz" in text
