"""Fixtures of the marker tests: the bundled fishsim recordings, read once."""

from __future__ import annotations

import pytest

from symfish.data import FISHSIM_RECORDINGS, data_path
from symfish.markers import parse_scale, read_markers


@pytest.fixture(scope="session")
def fishsim():
    """The four bundled recordings, read at 60 fps with the 0.142 m head scale."""
    return {
        name: read_markers(data_path("fishsim/" + name), 60.0, parse_scale("0,1=0.142")) for name in FISHSIM_RECORDINGS
    }
