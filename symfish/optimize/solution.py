"""The result of one optimisation: a plain record, independent of the simulator.

:class:`Solution` carries the optimum (SI values by name), the solver's
status, iterations and time, and every limit's margin (what its constraint
row leaves of the limit: 0 = active, < 0 = violated) with its exact peak.
:func:`symfish.optimize.check.check_solution` re-simulates an optimum with
the plain simulator at a fine step and verifies it independently of the
transcription.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Solution", "GroupMargin", "ACTIVE_MARGIN"]

ACTIVE_MARGIN = 1e-3  #: a group whose margin is below this is reported as active


@dataclass(frozen=True)
class GroupMargin:
    """How much of one limit is left.

    ``margin``: the limit minus its constraint row (a smooth max over the
    nodes, which slightly over-estimates the peak), in the limit's normalised
    units (1 = the whole servo envelope); 0 = active, < 0 = violated.
    ``peak``: the exact maximum over the nodes in the same units (envelope
    use, |τ|/τ_max, |q̇|/ω_max, angle as a fraction of its half-range, squared
    end distance over tolerance²).
    """

    name: str
    margin: float
    peak: float

    @property
    def active(self) -> bool:
        """True when the limit binds at the optimum."""
        return abs(self.margin) < ACTIVE_MARGIN


@dataclass(frozen=True)
class Solution:
    """One solve: values (SI), objective, status and constraint margins."""

    scenario: str
    values: dict[str, float]
    wave_params: tuple[float, ...]
    objective: float
    metrics: dict[str, float]
    status: str
    success: bool
    iterations: int
    wall_s: float
    margins: tuple[GroupMargin, ...]
    start: dict[str, float] = field(default_factory=dict)
    z: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    #: IPOPT trial points whose rollout diverged (non-finite), stepped back from
    nan_evaluations: int = 0
    #: IPOPT's multipliers of the constraint rows (Lagrangian ``f + lam_gᵀ g``), for sensitivities
    lam_g: np.ndarray | None = field(default=None, repr=False)
    lam_x: np.ndarray | None = field(default=None, repr=False)  #: IPOPT's multipliers of the bounds on z
    #: the hydrodynamic coefficients solved with (``Problem.coefficient_names``; empty = the model file's)
    coefficients: tuple[float, ...] = ()
    #: the constraint rows' upper bounds it was solved with (None: the problem's own)
    ubg: np.ndarray | None = field(default=None, repr=False)

    @property
    def active(self) -> list[GroupMargin]:
        """The constraint groups that bind at the optimum."""
        return [m for m in self.margins if m.active]

    def violations(self, tol: float = 1e-6) -> dict[str, float]:
        """Each violated group and by how much (fraction of its limit); a non-finite margin counts as inf."""
        return {m.name: (-m.margin if np.isfinite(m.margin) else np.inf) for m in self.margins if not m.margin >= -tol}

    def is_feasible(self, tol: float = 1e-6) -> bool:
        """True when the objective is finite and every constraint holds within ``tol``."""
        return bool(np.isfinite(self.objective)) and not self.violations(tol)

    def to_dict(self) -> dict:
        """A JSON-able summary."""
        return {
            "scenario": self.scenario,
            "values": self.values,
            "objective": self.objective,
            "metrics": self.metrics,
            "status": self.status,
            "success": self.success,
            "iterations": self.iterations,
            "wall_s": self.wall_s,
            "start": self.start,
            "active": [m.name for m in self.active],
            "margins": {m.name: m.margin for m in self.margins},
            "peaks": {m.name: m.peak for m in self.margins},
        }
