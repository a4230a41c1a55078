"""symfish.infra.background: a call on its own thread, joined where its result is needed, and the GIL's
switch interval shortened while the two share it."""

from __future__ import annotations

import sys
import threading

import pytest

from symfish.infra.background import beside, prompt_switching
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
