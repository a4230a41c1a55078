"""Data sets shipped with symfish, each in a folder with its own licence and README.

``fishsim/``: four tracked-marker recordings of a real tendon-driven robotic fish
(Soft Robotics Lab, ETH Zürich, MIT licence — ``fishsim/LICENSE``). Find the
files with :func:`data_path`.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from symfish.infra.errors import SymfishError

__all__ = ["data_path", "FISHSIM_RECORDINGS"]

FISHSIM_RECORDINGS = ("markers_f0_50.csv", "markers_f1_00.csv", "markers_f1_75.csv", "markers_f2_25.csv")


def data_path(name: str) -> Path:
    """Path of a bundled data file, e.g. ``data_path("fishsim/markers_f1_00.csv")``."""
    path = Path(str(resources.files("symfish.data").joinpath(name)))
    if not path.exists():
        raise SymfishError(f"no bundled data file {name!r} (looked in {path.parent})")
    return path
