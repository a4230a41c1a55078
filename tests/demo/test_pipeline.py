"""The demo as a library job: ``run_demo`` runs its stages in order, reports through any ``DemoIO``,
records a failing stage and goes on; the CLI only prints what it reports (tests/cli/test_cli_demo.py)."""

from __future__ import annotations

import os
from pathlib import Path

from symfish.demo import DemoOptions, PlainIO, run_demo
from symfish.demo.pipeline import stage_derive
from symfish.infra.errors import SimulationError


def _failing(demo: DemoOptions, io) -> list[Path]:  # noqa: ANN001 - a DemoIO
    io.title("broken")
    raise SimulationError("stopped on purpose")


def _writing(demo: DemoOptions, io) -> list[Path]:  # noqa: ANN001 - a DemoIO
    path = demo.out / "one.txt"
    path.write_text("written\n")
    return io.files([path])


def test_a_failing_stage_is_recorded_and_the_next_one_runs(tmp_path):
    lines: list[str] = []
    report = run_demo(DemoOptions(tmp_path / "out"), PlainIO(lines.append), stages=[_failing, _writing])
    assert report.failed == ["_failing"]
    assert [o.name for o in report.outcomes] == ["_failing", "_writing"]
    assert report.outcomes[0].error == "stopped on purpose" and report.outcomes[0].files == ()
    assert report.outcomes[1].files == (tmp_path / "out" / "one.txt",)
    assert lines == [
        "== broken ==",
        "error: _failing failed: stopped on purpose",
        f"files: {tmp_path / 'out' / 'one.txt'}",
    ]


def test_the_derive_stage_writes_its_c_code_and_plot_through_plain_lines(tmp_path):
    lines: list[str] = []
    report = run_demo(DemoOptions(tmp_path, "paper_fish", quick=True), PlainIO(lines.append), stages=[stage_derive])
    assert not report.failed
    files = report.outcomes[0].files
    assert tmp_path / "poses.png" in files and tmp_path / "codegen" / "paper_fish" / "paper_fish.c" in files
    assert all(p.stat().st_size > 0 for p in files)
    assert lines[0] == "== 1. dynamics of paper_fish =="
    assert any(line.startswith("coordinates q = (x, y, psi") for line in lines), lines
    assert lines[-1].startswith("files: ")


def _beside_writing(demo: DemoOptions, io) -> list[Path]:  # noqa: ANN001 - a DemoIO
    io.title("beside")
    with io.step("working"):
        path = demo.out / "pid.txt"
        path.write_text(str(os.getpid()))
    io.say("not live" if not io.live else "live", "note")
    return io.files([path])


def _beside_failing(demo: DemoOptions, io) -> list[Path]:  # noqa: ANN001 - a DemoIO
    io.say("about to stop")
    raise SimulationError("stopped beside")


def test_stages_beside_run_in_another_process_and_report_in_stage_order(tmp_path):
    lines: list[str] = []
    out = tmp_path / "out"
    stages = [_beside_writing, _failing, _beside_failing, _writing]
    report = run_demo(DemoOptions(out), PlainIO(lines.append), stages=stages, beside=[_beside_writing, _beside_failing])
    assert int((out / "pid.txt").read_text()) != os.getpid()  # it ran in the other process
    assert [o.name for o in report.outcomes] == [s.__name__ for s in stages]
    assert report.failed == ["_failing", "_beside_failing"]
    assert report.outcomes[0].files == (out / "pid.txt",) and report.outcomes[2].error == "stopped beside"
    assert lines[0] == "== beside =="
    assert lines[1].startswith("working: done in ") and lines[1].endswith(" s (beside the stages before it)")
    assert lines[2:] == [
        "note: not live",
        f"files: {out / 'pid.txt'}",
        "== broken ==",
        "error: _failing failed: stopped on purpose",
        "about to stop",
        "error: _beside_failing failed: stopped beside",
        f"files: {out / 'one.txt'}",
    ]
