"""The fit's objective: the recordings replayed at one parameter vector, their residuals and Jacobian.

:class:`Objective` maps the fit's parameter vector ``θ`` (the fitted coefficients, then each
recording's start velocity ``(Ẋ, Ẏ, ψ̇)``) to the stacked residuals of every recording
(:func:`symfish.identify.track.run_case`, m/rad) and their exact Jacobian in ``θ``'s columns. It
replays once per point and keeps the last one: SciPy asks for a point's residuals, then its
Jacobian. A point whose replay diverges (a trial step the swim cannot follow) gets infinite
residuals, which SciPy's trust-region methods never accept; the start itself diverging is the
replay's error. It counts the rollouts, the Jacobians asked for and the divergences, and keeps
the cost ``|r|²`` of every point replayed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial

import numpy as np

from symfish.identify.cases import N_START, Replay, ReplayCase
from symfish.identify.track import CaseRun, run_case, side_by_side
from symfish.infra.errors import IdentifyError, SimulationError

__all__ = ["Objective"]


class Objective:
    """The residuals and Jacobian of ``cases`` at ``θ`` (module docstring): the model's coefficients
    ``c0`` with entries ``idx`` fitted; ``workers`` recordings replayed at once
    (:func:`~symfish.identify.track.side_by_side`); ``progress(i, |r|²)`` after each new point."""

    def __init__(
        self,
        replay: Replay,
        cases: Sequence[ReplayCase],
        c0: np.ndarray,
        idx: Sequence[int],
        workers: int | None = None,
        progress: Callable[[int, float], None] | None = None,
    ) -> None:
        self.replay, self.cases, self.c0, self.idx = replay, cases, c0, list(idx)
        self.k, self.workers, self.progress = len(self.idx), workers, progress
        self.counts = {"rollouts": 0, "jacobians": 0, "diverged": 0}
        self.history: list[float] = []  #: ``|r|²`` of every point replayed, in order (m²)
        self._diverged: set[bytes] = set()
        self._last: dict[bytes, tuple[np.ndarray, np.ndarray, list[CaseRun]]] = {}
        self._size = 0

    def coefficients(self, theta: np.ndarray) -> np.ndarray:
        """Every coefficient of the model at ``θ`` (the fitted ones from it, the others ``c0``'s)."""
        c = self.c0.copy()
        c[self.idx] = theta[: self.k]
        return c

    def start_velocity(self, theta: np.ndarray, i: int) -> np.ndarray:
        """Recording ``i``'s start velocity ``(Ẋ, Ẏ, ψ̇)`` in ``θ`` (m/s, rad/s)."""
        return theta[self.k + N_START * i : self.k + N_START * (i + 1)]

    def evaluate(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(residuals, Jacobian) at ``θ``; replayed unless ``θ`` was the last point."""
        key = theta.tobytes()
        if key not in self._last:
            try:
                runs = side_by_side(
                    [
                        partial(run_case, self.replay, case, self.coefficients(theta), v0=self.start_velocity(theta, i))
                        for i, case in enumerate(self.cases)
                    ],
                    self.workers,
                )
            except SimulationError:
                if not self.history:  # the start itself: nothing to fall back on
                    raise
                self.counts["diverged"] += 1  # a trial step the swim cannot follow: rejected, not fatal
                self._diverged.add(key)
                return np.full(self._size, np.inf), np.zeros((self._size, theta.size))
            self._size = sum(run.r.size for run in runs)
            self.counts["rollouts"] += len(runs)
            r = np.concatenate([run.r for run in runs])
            self._last = {key: (r, self._jacobian(theta.size, runs), runs)}
            self.history.append(float(r @ r))
            if self.progress:
                self.progress(len(self.history), self.history[-1])
        return self._last[key][0], self._last[key][1]

    def _jacobian(self, width: int, runs: Sequence[CaseRun]) -> np.ndarray:
        """The recordings' Jacobians in ``θ``'s columns: the fitted coefficients', then each one's start."""
        blocks, nc = [], self.replay.n_coefficients
        for i, run in enumerate(runs):
            B = np.zeros((run.r.size, width))
            B[:, : self.k] = run.J[:, self.idx]
            B[:, self.k + N_START * i : self.k + N_START * (i + 1)] = run.J[:, nc:]
            blocks.append(B)
        return np.concatenate(blocks)

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        """The stacked residuals at ``θ`` (SciPy's ``fun``)."""
        return self.evaluate(theta)[0]

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """The Jacobian at ``θ`` (SciPy's ``jac``), counted."""
        if theta.tobytes() in self._diverged:  # scipy never accepts a non-finite trial point
            raise IdentifyError("the fit asked for the Jacobian at a point whose replay diverged")
        self.counts["jacobians"] += 1
        return self.evaluate(theta)[1]

    def runs(self, theta: np.ndarray) -> list[CaseRun]:
        """The replays of ``θ``, the last point evaluated."""
        return self._last[theta.tobytes()][2]
