"""The demo as a library job: ``run_demo`` runs its stages in order, reports through any ``DemoIO``,
records a failing stage and goes on; the CLI only prints what it reports (tests/cli/test_cli_demo.py)."""

from __future__ import annotations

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
