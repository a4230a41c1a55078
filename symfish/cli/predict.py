"""``symfish predict`` (implemented with ``identify`` in :mod:`symfish.cli.identify`)."""

from __future__ import annotations

from symfish.cli.identify import add_predict_parser as add_parser
from symfish.cli.identify import run_predict_cli as run

__all__ = ["add_parser", "run"]
