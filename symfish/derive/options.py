"""What ``symfish derive --show`` can print — standard library only, for the command line's help."""

from __future__ import annotations

__all__ = ["WHAT_HELP"]

WHAT_HELP = "D, C, h, c, T_i_j (frame i to frame j, 0 = head), or one entry such as D[3,4]"
