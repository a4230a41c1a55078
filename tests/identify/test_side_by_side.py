"""The recordings replay in turn by default; side by side (threads, opt-in through track.MAX_WORKERS or a
call's ``workers``, which symfish identify asks for when a core is free): the
same fit as one after the other, bit for bit, with the VM's replay and with the compiled one (two recordings of
one length share its rollout Function), errors in order, and a forked worker that inherits the parent's pool
still runs."""

from __future__ import annotations

import multiprocessing as mp
from functools import partial

import numpy as np
import pytest

from symfish.identify import track
from symfish.identify.fit import identify
from symfish.identify.replay import build_replay
from symfish.infra.errors import IdentifyError, SimulationError
from symfish.model import load_model
from tests.helpers.identify import FPS, TRUE, synthetic_case


@pytest.fixture
def two_workers(monkeypatch):
    monkeypatch.setattr(track, "_workers", lambda: 2)
    monkeypatch.setattr(track, "MAX_WORKERS", None)  # side by side (opt-in)


def test_results_come_in_order_and_the_first_error_in_order_is_raised(two_workers):
    assert track.side_by_side([lambda i=i: i * i for i in range(5)]) == [0, 1, 4, 9, 16]

    def fails(msg):
        def call():
            raise SimulationError(msg)

        return call

    with pytest.raises(SimulationError, match="first"):
        track.side_by_side([lambda: 1, fails("first"), fails("second")])


def _child(queue) -> None:
    queue.put(track.side_by_side([lambda: 2, lambda: 3]))


def test_closed_pools_leave_no_thread_and_are_made_again(two_workers):
    import threading

    track.close_pools()  # any an earlier test left
    before = threading.active_count()
    assert track.side_by_side([lambda: 0, lambda: 1], workers=2) == [0, 1]
    assert threading.active_count() > before and track._POOL
    track.close_pools()
    assert threading.active_count() == before and not track._POOL
    assert track.side_by_side([lambda: 2, lambda: 3], workers=2) == [2, 3]
    track.close_pools()


@pytest.mark.parametrize("workers", [0, -1, 1.5])
def test_the_fit_refuses_workers_below_one(paper_replay, tmp_path, workers):
    case = synthetic_case(paper_replay, tmp_path, "slow", 0.9, 0.0015, 1, 3)
    with pytest.raises(IdentifyError, match="workers"):
        identify(paper_replay, [case], fit=("drag",), workers=workers)


def test_a_forked_child_gets_a_pool_of_its_own(two_workers):
    assert track.side_by_side([lambda: 0, lambda: 1]) == [0, 1]  # the parent's pool exists now
    assert track._POOL
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_child, args=(queue,))
    child.start()
    child.join(60)
    assert child.exitcode == 0 and queue.get(timeout=5) == [2, 3]


def test_the_recordings_replay_in_turn_by_default():
    """Side by side is opt-in (track.MAX_WORKERS): the same fit, but not reliably faster on shared cores."""
    assert track.MAX_WORKERS == 1


def _fits_in_turn_and_side_by_side(replay, cases, monkeypatch):
    fits = []
    monkeypatch.setattr(track, "MAX_WORKERS", None)
    for workers in (1, 2):
        monkeypatch.setattr(track, "_workers", lambda w=workers: w)
        fits.append(identify(replay, cases, fit=("friction", "drag")))
    return fits


def _same(one, two) -> bool:
    return (
        np.array_equal(one.values, two.values)
        and np.array_equal(one.std_errors, two.std_errors)
        and np.array_equal(one.covariance, two.covariance)
        and one.history == two.history
        and one.rollouts == two.rollouts
    )


def test_the_fit_side_by_side_is_the_fit_in_turn(paper_replay, tmp_path, monkeypatch):
    cases = [
        synthetic_case(paper_replay, tmp_path, "slow", 0.9, 0.0015, 1, 3),
        synthetic_case(paper_replay, tmp_path, "fast", 1.6, 0.0015, 2, 3),
    ]
    assert _same(*_fits_in_turn_and_side_by_side(paper_replay, cases, monkeypatch))


def test_the_compiled_replay_side_by_side_is_the_fit_in_turn(tmp_path, monkeypatch):
    """The compiled library (as symfish identify runs it); both recordings have one length, so both
    threads call one rollout Function at once."""
    replay = build_replay(load_model("paper_fish"), FPS, order=1, substeps=2)
    cases = [
        synthetic_case(replay, tmp_path, "slow", 0.9, 0.0015, 1, 3),
        synthetic_case(replay, tmp_path, "fast", 1.6, 0.0015, 2, 3),
    ]
    assert cases[0].recording.n_frames == cases[1].recording.n_frames
    assert _same(*_fits_in_turn_and_side_by_side(replay, cases, monkeypatch))
    monkeypatch.setattr(track, "_workers", lambda: 2)
    rng = np.random.default_rng(7)
    for c in TRUE * rng.uniform(0.7, 1.3, (20, TRUE.size)):  # every output of both replays, many times over
        runs = track.side_by_side([partial(track.run_case, replay, case, c) for case in cases])
        for run, case in zip(runs, cases, strict=True):
            alone = track.run_case(replay, case, c)
            assert np.array_equal(run.poses, alone.poses) and np.array_equal(run.sensitivity, alone.sensitivity)


def test_max_workers_one_replays_in_turn_on_the_calling_thread(two_workers, monkeypatch):
    import threading

    monkeypatch.setattr(track, "MAX_WORKERS", 1)
    here = threading.get_ident()
    assert track.side_by_side([threading.get_ident, threading.get_ident]) == [here, here]
    assert here not in track.side_by_side([threading.get_ident, threading.get_ident], workers=2)  # asked for
    assert track.side_by_side([threading.get_ident, threading.get_ident], workers=1) == [here, here]
    monkeypatch.setattr(track, "MAX_WORKERS", None)
    assert here not in track.side_by_side([threading.get_ident, threading.get_ident])
