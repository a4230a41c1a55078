"""Fixtures of the identification tests: the paper fish's replay swimmer (interpreted: no compile)."""

from __future__ import annotations

import pytest

from symfish.identify.replay import build_replay
from symfish.model import load_model

FPS = 30.0


@pytest.fixture(scope="session")
def paper_replay():
    """Replay swimmer of the paper fish at 30 frames/s, Fourier order 1, CasADi VM (no C compile)."""
    return build_replay(load_model("paper_fish"), FPS, order=1, substeps=2, compiled=False)
