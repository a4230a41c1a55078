"""Shared fixtures for the export tests: the paper fish and a small gait table."""

from __future__ import annotations

import pytest

from symfish.export import SetpointTable, build_table
from symfish.model import FishModel, load_model
from tests.helpers.export import WAVE, gait_angles


@pytest.fixture(scope="session")
def paper_fish() -> FishModel:
    return load_model("paper_fish")


@pytest.fixture()
def table(paper_fish: FishModel) -> SetpointTable:
    return build_table(paper_fish, gait_angles(), 50.0, metadata={"wave": WAVE})
