"""Light facts for the command line (standard library only): `derive --show` targets, the floating bases."""

from __future__ import annotations

__all__ = ["WHAT_HELP", "BASES"]

#: The floating bases of a model file's ``base``: the planar head (x, y, yaw) or all six (x, y, z, yaw, pitch, roll).
BASES = ("planar", "6dof")

WHAT_HELP = "D, C, h, c, T_i_j (frame i to frame j, 0 = head), or one entry such as D[3,4]"
