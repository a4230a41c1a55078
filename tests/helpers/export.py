"""Test data shared by the export tests: a wave and its gait angles."""

from __future__ import annotations

import numpy as np

WAVE = {"family": "lh-cubic", "parameters": {"c1": 0.002, "c2": 0.00835, "c3": 0.01, "f_hz": 1.0}}


def gait_angles(n: int = 50, joints: int = 2) -> np.ndarray:
    """One period of a travelling sine on each joint (rad), n samples."""
    phase = 2 * np.pi * np.arange(n) / n
    return np.stack([(0.3 + 0.2 * j) * np.sin(phase - 0.8 * j) for j in range(joints)], axis=1)
