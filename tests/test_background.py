"""symfish.infra.background: the cores this process may run on, and whether one of them is spare."""

from __future__ import annotations

import os

import pytest

from symfish.infra import background
from symfish.infra.background import a_core_is_idle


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


@pytest.mark.parametrize(
    ("minute", "now", "free"),
    [(True, 8, True), (False, 1, True), (False, 2, False), (False, None, False)],
    ids=["the minute's load left a core", "nothing else runnable now", "another task runnable now", "no /proc"],
)
def test_a_core_is_free_when_the_minute_or_the_moment_leaves_one(monkeypatch, minute, now, free):
    monkeypatch.setattr(background, "a_core_is_idle", lambda: minute)
    monkeypatch.setattr(background, "runnable_now", lambda: now)
    monkeypatch.setattr(background, "usable_cores", lambda: 2)
    assert background.a_core_is_free() is free


@pytest.mark.skipif(not os.path.exists("/proc/loadavg"), reason="no /proc/loadavg")
def test_runnable_now_counts_this_process():
    now = background.runnable_now()
    assert isinstance(now, int) and now >= 1  # this process runs while it reads
