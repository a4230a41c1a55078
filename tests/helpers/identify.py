"""Synthetic recordings for the identification tests: the model swims known coefficients and its
head is tracked with noise and dropped frames, written as CSV and read back with --repair."""

from __future__ import annotations

import math

import numpy as np

from symfish.identify.replay import ReplayCase, initial_state
from symfish.identify.track import run_case
from symfish.markers import head_track, read_markers
from symfish.markers.gait import MeasuredGait

__all__ = ["FPS", "N", "TRUE", "WARM", "synthetic_case"]

FPS = 30.0
N = 91  # 3 s
WARM = 60  # 2 s of swimming before the recording starts
TRUE = np.array([1.0, 2.4, 0.045, 0.8])  # what the synthetic water really is


def _gait(f: float, amp: float) -> MeasuredGait:
    coeffs = np.array([[0.0, amp * 0.6, 0.0], [0.0, amp * math.cos(1.2), amp * math.sin(1.2)]])
    t = np.arange(N) / FPS
    return MeasuredGait("synthetic", f, 1, coeffs, 0.0, 0.0, 0.0, (0.0,), t, np.zeros((N, 2)))


def synthetic_case(
    replay, tmp_path, name: str, f: float, noise_m: float, seed: int, drop: int, truth_c: np.ndarray = TRUE
) -> ReplayCase:
    """A recording made by the model itself (true coefficients), written as CSV, read back with --repair."""
    model = replay.model
    gait = _gait(f, 0.5)
    d = 0.1
    # the truth swims WARM frames (from 0.15 m/s straight ahead) before the recording starts at t = 0,
    # so the recording shows a steady swim, as a real one does
    x0 = np.array([-WARM / FPS, 0.0, 0.0, 0.0, 0.15, 0.0, 0.0])
    truth = ReplayCase(None, gait, None, x0, d)  # type: ignore[arg-type]
    poses = run_case(replay, _PosesOnly(truth, WARM + N), truth_c, with_jacobian=False).poses[WARM:]
    e = np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], 1)
    front = poses[:, :2] + model.links[0].length_m * e
    rear = front - d * e
    rng = np.random.default_rng(seed)
    xy = np.stack([front, rear], 1) + rng.normal(0, noise_m, (N, 2, 2))
    rows = [",".join(f"{v:.6f}" for v in row) for row in xy.reshape(N, 4)]
    for k in rng.choice(np.arange(5, N - 5), drop, replace=False):  # dropped frames: empty cells
        rows[k] = ",,,"
    path = tmp_path / f"{name}.csv"
    path.write_text("\n".join(rows) + "\n")
    rec = read_markers(path, FPS, None, (0, 1), repair=True, min_frames=30)
    assert rec.repairs["missing"] == 2 * drop
    track = head_track(rec)
    return ReplayCase(rec, gait, track, initial_state(model, track, f, d), d)


class _PosesOnly:
    """A ReplayCase stand-in for generating the truth (no recording, no track)."""

    def __init__(self, case: ReplayCase, n: int) -> None:
        self.gait, self.x0, self.head_distance_m = case.gait, case.x0, case.head_distance_m
        self.recording = type("R", (), {"n_frames": n, "file": "truth"})()
        self.track = type("T", (), {"xy": np.zeros((n, 2)), "yaw": np.zeros(n), "t": np.arange(n) / FPS})()
