"""run_identify draws identify.png's first half (symfish.identify.plots.begin_fit) on a thread of its own
beside the fit when a core is idle, else in turn: the page is the one plot_fit draws on the caller's
thread, and a run that fails leaves no figure open (nor the GIL's switch interval changed), either way."""

from __future__ import annotations

import hashlib
import sys

import pytest

from symfish.identify import plots, run
from symfish.identify.track import run_case
from symfish.infra.background import beside
from symfish.infra.errors import IdentifyError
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
    page = beside(lambda: plots.begin_fit(paper_replay.model, cases, "title"))
    [run_case(paper_replay, c, TRUE) for c in cases]  # the fit's place: replays while the page begins
    halves = page.result().finish(paper_replay, poses, tmp_path / "halves.png", beats)
    assert _png(halves) == _png(whole)


@pytest.mark.parametrize("idle", [True, False], ids=["page beside the fit", "page in turn"])
def test_a_failed_fit_leaves_no_figure_open(paper_replay, cases, tmp_path, monkeypatch, idle):
    monkeypatch.setattr(run, "load_cases", lambda *a, **k: (paper_replay, cases, 0.0))
    monkeypatch.setattr(run, "a_core_is_idle", lambda: idle)

    def fails(*a, **k):
        raise IdentifyError("the fit failed")

    monkeypatch.setattr(run, "identify", fails)
    before, interval = plots.plt.get_fignums(), sys.getswitchinterval()
    with pytest.raises(IdentifyError, match="the fit failed"):
        run.run_identify("paper_fish", ["unused.csv"], 30.0, None, (0, 1), tmp_path / "out")
    assert plots.plt.get_fignums() == before and sys.getswitchinterval() == interval
    assert not (tmp_path / "out" / "identify.png").exists()
