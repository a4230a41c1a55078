"""Helpers shared by the gait tests: the joint angles of the chain-drawn polyline."""

import math

import numpy as np


def polyline_angles(t: np.ndarray, a1: float, a2: float, f: float, lag: float) -> np.ndarray:
    """The joint angles (rad) that draw the polyline midline at times t (s)."""
    w = 2 * math.pi * f * np.asarray(t, dtype=float)
    return np.stack([a1 * np.sin(w), a2 * np.sin(w - lag)], axis=-1)
