"""Fixtures for the derivation tests (helpers live in ``tests.helpers.derive``)."""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Callable

import pytest

from symfish.model import FishModel, bundled_model_path, load_model
from tests.helpers.derive import chain_model, chain_table


@pytest.fixture(scope="session")
def make_chain() -> Callable[..., FishModel]:
    """Factory fixture: ``make_chain(n, base="planar", seed=0, spatial_dh=True)``."""
    return chain_model


@pytest.fixture(scope="session")
def make_chain_table() -> Callable[..., dict]:
    """Factory fixture returning a fresh (mutable) chain table."""
    return lambda *a, **k: copy.deepcopy(chain_table(*a, **k))


@pytest.fixture(scope="session")
def paper_fish() -> FishModel:
    """The bundled paper fish."""
    return load_model("paper_fish")


@pytest.fixture(scope="session")
def paper_fish_table() -> dict:
    """The paper fish's parsed TOML table (deep-copy before mutating)."""
    return tomllib.loads(bundled_model_path("paper_fish").read_text(encoding="utf-8"))


@pytest.fixture(scope="session")
def paper_fish_text() -> str:
    """The paper fish's TOML text."""
    return bundled_model_path("paper_fish").read_text(encoding="utf-8")
