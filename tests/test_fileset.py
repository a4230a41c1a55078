"""A run's files are written as a set (issue 11 defect 5): a failure or a kill between two files
never leaves a new table beside an old figure unnoticed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import symfish.studies.ore_plots as ore_plots
from symfish.infra.errors import ExportError
from symfish.infra.fileset import FileSet, check_set
from symfish.studies.ore_result import ORESweep, SweepSpec

ROOT = Path(__file__).resolve().parents[1]
F, LAM = np.array([0.5, 1.0, 1.5]), np.array([1.2, 1.7])


def _sweep(scale: float) -> ORESweep:
    return ORESweep(F, LAM, scale * np.arange(6.0).reshape(2, 3) / 100, SweepSpec())


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def test_failure_between_files_leaves_the_old_set_whole(tmp_path, monkeypatch):
    """Fails before the fix: ore.csv was rewritten, then ore_lines.png failed, the old one stayed."""
    ore_plots.write_sweep(_sweep(1.0), tmp_path)
    before = _snapshot(tmp_path)
    real_save = ore_plots.save

    def failing_save(fig, path):
        if Path(path).name == "ore_lines.png":
            raise OSError("disk full (injected)")
        return real_save(fig, path)

    monkeypatch.setattr(ore_plots, "save", failing_save)
    with pytest.raises(OSError, match="injected"):
        ore_plots.write_sweep(_sweep(2.0), tmp_path)
    assert _snapshot(tmp_path) == before  # every old file untouched, nothing new
    assert set(check_set(tmp_path, "ore")) == {"ore.csv", "ore_map.png", "ore_lines.png"}
    assert not [p for p in tmp_path.iterdir() if p.is_dir()]  # staging removed


def test_check_set_refuses_a_mixed_or_unfinished_folder(tmp_path):
    files = ore_plots.write_sweep(_sweep(1.0), tmp_path)
    assert [p.name for p in files][-1] == "ore.manifest.json"
    (tmp_path / "ore.csv").write_text("f_hz\n")  # another run's table
    with pytest.raises(ExportError, match="not the file of this"):
        check_set(tmp_path, "ore")
    (tmp_path / "ore.manifest.json").unlink()  # a commit interrupted after it removed the old manifest
    with pytest.raises(ExportError, match="no complete 'ore' result set"):
        check_set(tmp_path, "ore")


def test_foreign_files_kept_and_stale_staging_removed(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True
    ).stdout.strip()
    stale = tmp_path / f".ore.staging-{dead}-abc"
    stale.mkdir()
    (stale / "ore.csv").write_text("half")
    with FileSet(tmp_path, "ore") as fs:
        fs.path("a.txt").write_text("a")
    assert (tmp_path / "notes.txt").read_text() == "mine" and not stale.exists()
    assert json.loads((tmp_path / "ore.manifest.json").read_text())["files"].keys() == {"a.txt"}
    with pytest.raises(ExportError, match="never written"), FileSet(tmp_path, "ore") as fs:
        fs.path("b.txt")
    assert (tmp_path / "a.txt").exists() and not (tmp_path / "b.txt").exists()


WRITER = textwrap.dedent("""
    import sys, numpy as np
    from pathlib import Path
    from symfish.studies.ore_plots import write_sweep
    from symfish.studies.ore_result import ORESweep, SweepSpec
    F, LAM = np.array([0.5, 1.0, 1.5]), np.array([1.2, 1.7])
    out, k = Path(sys.argv[1]), 0
    while True:
        k += 1
        if k == 2:
            print("ready", flush=True)  # one set written: kill from here on
        write_sweep(ORESweep(F, LAM, (1 + k % 2) * np.arange(6.0).reshape(2, 3) / 100, SweepSpec()), out)
""")


def test_sweep_writer_killed_at_random_moments(tmp_path):
    """SIGKILL a process rewriting a sweep's set in a loop: every folder is one whole set or refused."""
    rng = np.random.default_rng(11)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    ref = {}
    for k in (1, 2):  # the two sets the writer alternates between
        ore_plots.write_sweep(
            ORESweep(F, LAM, k * np.arange(6.0).reshape(2, 3) / 100, SweepSpec()), tmp_path / f"ref{k}"
        )
        ref[k] = _snapshot(tmp_path / f"ref{k}")
    out, whole, refused = tmp_path / "out", 0, 0
    for _ in range(5):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(out)], env=env, stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(float(rng.uniform(0.3, 1.5)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        if not (out / "ore.manifest.json").exists() and not (out / "ore.csv").exists():
            continue  # killed before the first commit
        try:
            files = check_set(out, "ore")
        except ExportError:
            refused += 1  # killed inside a commit: the folder says it is not a whole set
            continue
        whole += 1
        got = {name: p.read_bytes() for name, p in files.items()}
        assert any(all(got[n] == r[n] for n in got) for r in ref.values())  # exactly one run's files
    assert whole + refused >= 4 and whole >= 3


STAGER = textwrap.dedent("""
    import sys, time
    from symfish.infra.fileset import FileSet
    with FileSet(sys.argv[1], "ore") as fs:
        fs.path("ore.csv").write_text("half")
        print("staged", flush=True)
        time.sleep(600)
""")


def _staging(folder: Path) -> list[Path]:
    return sorted(folder.glob(".ore.staging-*"))


def test_a_killed_writer_not_yet_reaped_leaves_nothing_to_the_next_run(tmp_path):
    """Fails before: the killed writer, a zombie until its parent waits, still 'had' its pid."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-c", STAGER, str(tmp_path)], env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "staged"
        assert len(_staging(tmp_path)) == 1
        proc.send_signal(signal.SIGKILL)
        deadline = time.monotonic() + 60
        while Path(f"/proc/{proc.pid}/stat").read_text().split(") ")[1][0] != "Z":  # dead, not reaped
            assert time.monotonic() < deadline
            time.sleep(0.01)
        with FileSet(tmp_path, "ore") as fs:
            fs.path("a.txt").write_text("a")
        assert _staging(tmp_path) == []
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()


def test_an_unlocked_staging_folder_under_a_living_pid_is_stale(tmp_path):
    """Fails before: a folder named after a pid that is alive (here this one: a reused pid) was kept."""
    stale = tmp_path / f".ore.staging-{os.getpid()}-old"
    stale.mkdir()
    (stale / ".lock").write_text("")
    with FileSet(tmp_path, "ore") as fs:
        fs.path("a.txt").write_text("a")
    assert not stale.exists()


def test_a_live_writers_staging_is_kept_by_another_run(tmp_path):
    with FileSet(tmp_path, "ore") as first:
        first.path("a.txt").write_text("first")
        with FileSet(tmp_path, "ore") as second:
            second.path("a.txt").write_text("second")
            assert len(_staging(tmp_path)) == 2
        assert first.path("a.txt").read_text() == "first"
    assert (tmp_path / "a.txt").read_text() == "first" and _staging(tmp_path) == []


def test_a_sweep_removes_stale_staging_before_it_computes(tmp_path, monkeypatch):
    """Fails before: only a sweep that got as far as writing its files cleaned up."""
    import symfish.studies.ore as ore

    stale = tmp_path / f".ore.staging-{os.getpid()}-old"
    stale.mkdir()
    (stale / ".lock").write_text("")

    def stop(*args, **kwargs):
        raise RuntimeError("stopped before computing")

    monkeypatch.setattr(ore, "build_fish", stop)
    with pytest.raises(RuntimeError, match="stopped"):
        ore.run_sweep([1.0], [1.5], tmp_path)
    assert not stale.exists()
