"""Interop tests reuse the derivation tests' random chains and cached compilations."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent / "derive"))  # derive_helpers
sys.path.insert(0, str(Path(__file__).parent))  # interop_helpers
