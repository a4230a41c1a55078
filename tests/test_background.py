"""symfish.infra.background: a call on its own thread, joined where its result is needed."""

from __future__ import annotations

import threading

import pytest

from symfish.infra.background import beside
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
