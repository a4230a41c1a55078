"""symfish.infra.background: a call on its own thread, joined where its result is needed, and the GIL's
switch interval shortened while the two share it."""

from __future__ import annotations

import sys
import threading

import pytest

from symfish.infra import background
from symfish.infra.background import a_core_is_idle, beside, in_turn, prompt_switching
from symfish.infra.errors import SymfishError


def test_the_result_is_the_calls_value_computed_on_another_thread():
    here = threading.get_ident()
    assert beside(threading.get_ident).result() != here
    assert beside(lambda: [1, 2]).result() == [1, 2]


def test_the_calls_exception_is_raised_by_result_in_the_caller():
    def fails():
        raise SymfishError("from the page's thread")

    with pytest.raises(SymfishError, match="from the page's thread"):
        beside(fails).result()


def test_discard_cleans_up_a_result_and_drops_an_exception():
    cleaned = []
    beside(lambda: "page").discard(cleaned.append)
    assert cleaned == ["page"]

    def fails():
        raise SymfishError("dropped")

    beside(fails).discard(cleaned.append)  # no exception here: the caller raises its own
    assert cleaned == ["page"]


def test_prompt_switching_shortens_the_interval_in_its_block_and_restores_it():
    before = sys.getswitchinterval()
    with prompt_switching(before / 5):
        assert sys.getswitchinterval() == pytest.approx(before / 5)
    assert sys.getswitchinterval() == before
    with prompt_switching(before * 5):  # never longer than it was
        assert sys.getswitchinterval() == before
    with pytest.raises(SymfishError), prompt_switching(before / 5):
        raise SymfishError("inside")
    assert sys.getswitchinterval() == before


def test_in_turn_calls_here_and_now_behind_the_same_result_and_discard():
    calls = []
    done = in_turn(lambda: calls.append(threading.get_ident()) or "page")
    assert calls == [threading.get_ident()]  # made before in_turn returned, on this thread
    assert done.result() == "page"

    def fails():
        raise SymfishError("in turn")

    failed = in_turn(fails)
    with pytest.raises(SymfishError, match="in turn"):
        failed.result()
    cleaned = []
    failed.discard(cleaned.append)
    in_turn(lambda: "page").discard(cleaned.append)
    assert cleaned == ["page"]


@pytest.mark.parametrize(("load", "idle"), [(0.2, True), (1.0, True), (1.3, False), (5.0, False)])
def test_a_core_is_idle_when_the_load_leaves_one_of_the_cores(monkeypatch, load, idle):
    monkeypatch.setattr(background.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.setattr(background.os, "getloadavg", lambda: (load, 0.0, 0.0))
    assert a_core_is_idle() is idle


def test_no_load_average_means_no_idle_core_assumed(monkeypatch):
    def unavailable():
        raise OSError("no load average")

    monkeypatch.setattr(background.os, "getloadavg", unavailable)
    assert a_core_is_idle() is False


def test_the_local_pool_counts_the_cores_this_process_may_run_on(monkeypatch):
    from symfish.infra.executor import LocalExecutor

    monkeypatch.setattr(background.os, "sched_getaffinity", lambda pid: {3}, raising=False)
    assert background.usable_cores() == 1
    assert LocalExecutor().workers == 1  # not os.cpu_count(): a pool wider than the affinity only queues
    assert LocalExecutor(4).workers == 4  # an explicit width is kept
