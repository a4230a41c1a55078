"""The reader tests import their fuzz strategies from fuzz_helpers beside them."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # fuzz_helpers
