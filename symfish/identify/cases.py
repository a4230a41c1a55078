"""A replay's data: :class:`Replay` (a model's compiled one-frame step with sensitivities) and
:class:`ReplayCase` (one recording ready to replay), as :mod:`symfish.identify.replay` builds them."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.markers.measured import MeasuredGait
from symfish.markers.read import Recording
from symfish.markers.summary import HeadTrack
from symfish.model.fish import FishModel
from symfish.swim.swimmer import SwimSystem

__all__ = ["N_START", "Replay", "ReplayCase"]


N_START = 3  # initial base velocities (Ẋ, Ẏ, ψ̇) carried as sensitivity columns


@dataclass(frozen=True)
class Replay:
    """A model's replay swimmer: ``system`` and the compiled one-frame step with sensitivities."""

    model: FishModel
    system: SwimSystem
    order: int
    fps: float
    substeps: int
    frame: ca.Function
    _rollouts: dict[int, ca.Function] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_coefficients(self) -> int:
        """Number of runtime coefficients (the model's records; 4 with no optional term)."""
        return len(self.system.coefficient_names)

    def rollout(self, n_frames: int) -> ca.Function:
        """``(x₀, S₀, p) → (X, S)``: ``n_frames − 1`` frame steps in one call (``frame``'s
        ``mapaccum``, looped by CasADi, not Python), every state and sensitivity side by side."""
        if n_frames not in self._rollouts:
            steps = self.frame.mapaccum("frames", n_frames - 1, [0, 1], [0, 1])
            x, S, p = (ca.MX.sym(n, self.frame.sparsity_in(i)) for i, n in enumerate(("x", "S", "p")))
            self._rollouts[n_frames] = ca.Function("rollout", [x, S, p], steps(x, S, ca.repmat(p, 1, n_frames - 1)))
        return self._rollouts[n_frames]


@dataclass(frozen=True)
class ReplayCase:
    """One recording ready to replay: its gait, measured head track, start state, head-marker spacing."""

    recording: Recording
    gait: MeasuredGait
    track: HeadTrack
    x0: np.ndarray
    head_distance_m: float
