"""run_identify draws identify.png's first half (symfish.identify.plots.begin_fit) in a child process
beside the fit when a core is idle (symfish.identify.page), else in turn: the page is the one plot_fit
draws on the caller's thread, a page that fails in its process raises here, and a run that fails
leaves no figure open, no page written and no child process behind (nor the GIL's switch interval
changed), either way."""

from __future__ import annotations

import hashlib
import os
import sys
import threading
from functools import partial
from types import SimpleNamespace

import numpy as np
import pytest

from symfish.identify import page as page_module
from symfish.identify import plots, run
from symfish.identify.track import run_case
from symfish.infra.errors import ExportError, IdentifyError
from tests.helpers.identify import TRUE, synthetic_case


@pytest.fixture
def cases(paper_replay, tmp_path):
    return [synthetic_case(paper_replay, tmp_path, "slow", 0.9, 0.0015, 1, 3)]


BEAT_KEYS = (
    "yaw_amplitude_measured_deg",
    "yaw_amplitude_simulated_deg",
    "surge_amplitude_measured_m_s",
    "surge_amplitude_simulated_m_s",
    "tip_amplitude_ratio",
    "tip_phase_deg",
)


def _png(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_page_begun_on_another_thread_during_other_work_is_plot_fits_page(paper_replay, cases, tmp_path):
    poses = [run_case(paper_replay, c, TRUE, with_jacobian=False).poses for c in cases]
    beats = [dict.fromkeys(BEAT_KEYS, 1.0)]
    whole = plots.plot_fit(paper_replay, cases, poses, tmp_path / "whole.png", "title", beats)
    begun = []
    thread = threading.Thread(target=lambda: begun.append(plots.begin_fit(paper_replay.model, cases, "title")))
    thread.start()
    [run_case(paper_replay, c, TRUE) for c in cases]  # the fit's place: replays while the page begins
    thread.join()
    halves = begun[0].finish(paper_replay, poses, tmp_path / "halves.png", beats)
    assert _png(halves) == _png(whole)


def test_the_titles_set_at_their_height_are_where_matplotlib_places_them(paper_replay, cases, tmp_path, monkeypatch):
    """plots.TITLE_Y spares the draw its search for a title's place: the page is the same, bytes and all."""
    poses = [run_case(paper_replay, c, TRUE, with_jacobian=False).poses for c in cases]
    beats = [dict.fromkeys(BEAT_KEYS, 1.0)]
    set_here = plots.plot_fit(paper_replay, cases, poses, tmp_path / "set.png", "title", beats)
    monkeypatch.setattr(plots, "TITLE_Y", None)  # Matplotlib's automatic placement
    placed = plots.plot_fit(paper_replay, cases, poses, tmp_path / "placed.png", "title", beats)
    assert _png(set_here) == _png(placed)


forks = pytest.mark.skipif(not page_module.CAN_FORK, reason="the page's process is forked on Linux only")


@pytest.fixture
def forking(monkeypatch):
    """page_beside forks here even if the test runner has threads of its own (pytest-xdist's execnet:
    they hold none of the locks the page's child takes, its imports' and its streams')."""
    monkeypatch.setattr(page_module, "can_fork", lambda: page_module.CAN_FORK)


def _reaped(page) -> bool:
    try:
        os.waitpid(page.process, os.WNOHANG)
    except ChildProcessError:  # not a child any more: it ended and was waited for
        return True
    return False


@forks
def test_the_page_drawn_in_its_own_process_during_the_fit_is_plot_fits_page(paper_replay, cases, tmp_path, forking):
    poses = [run_case(paper_replay, c, TRUE, with_jacobian=False).poses for c in cases]
    beats = [dict.fromkeys(BEAT_KEYS, 1.0)]
    whole = plots.plot_fit(paper_replay, cases, poses, tmp_path / "whole.png", "title", beats)
    page = page_module.page_beside(partial(plots.begin_fit, paper_replay.model, cases, "title"), paper_replay)
    [run_case(paper_replay, c, TRUE) for c in cases]  # the fit's place: replays while the page begins
    page.finish(poses, tmp_path / "forked.png", beats)
    assert page.result() == tmp_path / "forked.png"
    assert _png(tmp_path / "forked.png") == _png(whole)
    assert page.process is not None and _reaped(page)


@forks
def test_a_page_that_fails_in_its_process_raises_here(paper_replay, cases, tmp_path, forking):
    poses = [run_case(paper_replay, c, TRUE, with_jacobian=False).poses for c in cases]
    (tmp_path / "a_file").write_text("not a folder")
    page = page_module.page_beside(partial(plots.begin_fit, paper_replay.model, cases, "title"), paper_replay)
    page.finish(poses, tmp_path / "a_file" / "identify.png", [dict.fromkeys(BEAT_KEYS, 1.0)])
    with pytest.raises(ExportError, match="cannot create directory"):  # the child's own, raised here
        page.result()
    assert _reaped(page)


@pytest.mark.parametrize("idle", [True, False], ids=["page beside the fit", "page in turn"])
def test_a_failed_fit_leaves_no_figure_open(paper_replay, cases, tmp_path, monkeypatch, idle, forking):
    monkeypatch.setattr(run, "load_cases", lambda *a, **k: (paper_replay, cases, 0.0))
    monkeypatch.setattr(run, "a_core_is_free", lambda: idle)

    def fails(*a, **k):
        raise IdentifyError("the fit failed")

    monkeypatch.setattr(run, "identify", fails)
    pages = []
    monkeypatch.setattr(run, "page_beside", lambda *a: pages.append(page_module.page_beside(*a)) or pages[-1])
    before, interval = plots.plt.get_fignums(), sys.getswitchinterval()
    with pytest.raises(IdentifyError, match="the fit failed"):
        run.run_identify("paper_fish", ["unused.csv"], 30.0, None, (0, 1), tmp_path / "out")
    assert plots.plt.get_fignums() == before and sys.getswitchinterval() == interval
    assert not (tmp_path / "out" / "identify.png").exists()
    assert len(pages) == (1 if idle else 0)
    assert all((p.process is not None) == page_module.CAN_FORK and (p.process is None or _reaped(p)) for p in pages)


@pytest.mark.parametrize("idle", [True, False], ids=["a core free", "no core free"])
def test_the_fit_and_its_replays_run_side_by_side_when_a_core_is_free(paper_replay, cases, tmp_path, monkeypatch, idle):
    """The rule that puts the page beside the fit also puts the fit's replays of the recordings side
    by side, and the threads are joined when the run ends; else in turn."""
    monkeypatch.setattr(run, "load_cases", lambda *a, **k: (paper_replay, cases, 0.0))
    monkeypatch.setattr(run, "a_core_is_free", lambda: idle)
    events = []

    class Page:
        def discard(self):
            events.append("page discarded")

    monkeypatch.setattr(run, "page_beside", lambda *a: events.append("page beside") or Page())
    monkeypatch.setattr(run, "page_in_turn", lambda *a: events.append("page in turn") or Page())
    poses = [np.zeros((c.recording.n_frames, 3)) for c in cases]
    fitted = SimpleNamespace(coefficients=TRUE, start_velocities=[c.x0[4:7] for c in cases], poses=poses)
    monkeypatch.setattr(run, "identify", lambda *a, workers=None, **k: events.append(("fit", workers)) or fitted)

    def beats(replay, case, P):
        events.append(("beats", P is poses[0]))
        raise IdentifyError("stopped here")

    monkeypatch.setattr(run, "beat_figures", beats)
    monkeypatch.setattr(run, "summarise", lambda rec: SimpleNamespace(as_dict=dict))  # a synthetic recording
    monkeypatch.setattr(run, "close_pools", lambda: events.append("threads joined"))
    with pytest.raises(IdentifyError, match="stopped here"):
        run.run_identify("paper_fish", ["unused.csv"], 30.0, None, (0, 1), tmp_path / "out")
    n = run.REPLAY_THREADS if idle else 1
    page = "page beside" if idle else "page in turn"
    assert events == [page, ("fit", n), ("beats", True), "page discarded"] + (["threads joined"] if idle else [])


def test_a_process_running_other_threads_does_not_fork(monkeypatch):
    """Python's threads, or native ones only the kernel counts (a BLAS pool's), or a count it cannot tell."""
    monkeypatch.setattr(page_module, "CAN_FORK", True)
    monkeypatch.setattr(page_module, "os_threads", lambda: 1)
    monkeypatch.setattr(page_module.threading, "active_count", lambda: 2)
    assert page_module.can_fork() is False
    monkeypatch.setattr(page_module.threading, "active_count", lambda: 1)
    assert page_module.can_fork() is True
    for native in (3, None):
        monkeypatch.setattr(page_module, "os_threads", lambda native=native: native)
        assert page_module.can_fork() is False


def test_the_kernel_counts_this_process_threads():
    import threading

    count = page_module.os_threads()
    if count is None:
        pytest.skip("no /proc/self/task here")
    started, stop = threading.Event(), threading.Event()
    t = threading.Thread(target=lambda: (started.set(), stop.wait()))
    t.start()
    started.wait()
    try:
        assert page_module.os_threads() == count + 1
    finally:
        stop.set()
        t.join()


def test_the_identify_verb_starts_numpy_with_a_one_thread_blas():
    """In a fresh process the verb's module sets OPENBLAS_NUM_THREADS before NumPy loads (unless set),
    so NumPy starts no native pool and identify.png's process may fork."""
    import subprocess

    code = (
        "import os, sys; os.environ.pop('OPENBLAS_NUM_THREADS', None); import symfish.cli.identify; "
        "import numpy, symfish.identify.page as p; print(os.environ['OPENBLAS_NUM_THREADS'], p.os_threads())"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    blas, threads = done.stdout.split()
    assert blas == "1" and threads in ("1", "None")
