"""run_case's call buffer reads arrays by pointer: every array it reads lives until the call returns.

The trap: just before the rollout runs, the buffer's call allocates arrays of the initial sensitivity's
size and fills them with junk, as another thread's replay did when the recordings replayed side by side.
NumPy hands a freshly freed small block to the next allocation of its size, so an input freed after
``set_arg`` (``S.ravel(order="F")`` was a temporary) would be read as junk: wrong sensitivities, poses
right, as the threaded fits' were.
"""

from __future__ import annotations

import numpy as np

from symfish.identify.cases import N_START, Replay
from symfish.identify.track import run_case
from tests.helpers.identify import TRUE, synthetic_case


class _Trapped:
    """A rollout whose buffer's call allocates junk of the sensitivity's size first."""

    def __init__(self, rollout, size: int) -> None:
        self.rollout, self.size = rollout, size

    def buffer(self):
        buf, call = self.rollout.buffer()

        def trapped():
            junk = [np.full(self.size, 1e3) for _ in range(8)]
            call()
            return junk

        return buf, trapped


def test_the_inputs_outlive_the_call(paper_replay, tmp_path, monkeypatch):
    case = synthetic_case(paper_replay, tmp_path, "slow", 0.9, 0.0015, 1, 3)
    clean = run_case(paper_replay, case, TRUE)
    size = case.x0.size * (paper_replay.n_coefficients + N_START)
    rollout = Replay.rollout
    monkeypatch.setattr(Replay, "rollout", lambda self, n: _Trapped(rollout(self, n), size))
    trapped = run_case(paper_replay, case, TRUE)
    assert np.array_equal(trapped.poses, clean.poses)
    assert np.array_equal(trapped.sensitivity, clean.sensitivity) and np.array_equal(trapped.J, clean.J)
