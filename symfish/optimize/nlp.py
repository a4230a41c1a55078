"""A built optimisation problem as data: :class:`Problem` (the NLP, its bounds and named
constraint groups) as :func:`symfish.optimize.problem.build_problem` returns it."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.infra.errors import ScenarioError
from symfish.optimize.scenario import Scenario, Variable
from symfish.swim.swimmer import SwimSystem

__all__ = ["ConstraintGroup", "Problem"]


@dataclass(frozen=True)
class ConstraintGroup:
    """Rows ``[start, stop)`` of g: one limit of one joint over all nodes (or the end condition)."""

    name: str
    start: int
    stop: int


@dataclass(frozen=True)
class Problem:
    """A built NLP: ``nlp`` (x scaled, p = start pose + target), bounds and named groups."""

    scenario: Scenario
    system: SwimSystem
    variables: tuple[Variable, ...]
    n_steps: int
    nlp: dict = field(repr=False)
    lbg: np.ndarray = field(repr=False)
    ubg: np.ndarray = field(repr=False)
    groups: tuple[ConstraintGroup, ...] = ()
    functions: dict[str, ca.Function] = field(default_factory=dict, repr=False)

    @property
    def names(self) -> tuple[str, ...]:
        """Decision-variable names."""
        return tuple(v.name for v in self.variables)

    @property
    def scale(self) -> np.ndarray:
        """Scale of each decision variable (SI)."""
        return np.array([v.scale for v in self.variables])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Scaled lower and upper bounds."""
        return (
            np.array([v.lower for v in self.variables]) / self.scale,
            np.array([v.upper for v in self.variables]) / self.scale,
        )

    def initial(self) -> np.ndarray:
        """The scenario's initial guess, scaled."""
        return np.array([v.initial for v in self.variables]) / self.scale

    @property
    def coefficient_names(self) -> tuple[str, ...]:
        """Names of the hydrodynamic coefficients at the end of ``p``."""
        return self.system.coefficient_names

    @property
    def dims(self) -> int:
        """Coordinates of a point: 2 (x, y) for a planar fish, 3 (x, y, z) on a 6-DOF base."""
        return len(self.scenario.start_m)

    @property
    def n_pose(self) -> int:
        """Entries of ``p`` before the coefficients: start (x, y[, z]), ψ, target (x, y[, z])."""
        return 2 * self.dims + 1

    def parameters(
        self, heading_rad: float | None = None, coefficients: np.ndarray | list[float] | None = None
    ) -> np.ndarray:
        """NLP parameter vector: start (x, y[, z], ψ), target (x, y[, z]), coefficients (default the model file's)."""
        sc = self.scenario
        psi = sc.start_heading_rad if heading_rad is None else heading_rad
        target = sc.target_m if sc.target_m is not None else (0.0,) * self.dims
        coef = self.system.default_coefficients if coefficients is None else coefficients
        coef = np.asarray(coef, dtype=float).ravel()
        if coef.size != len(self.coefficient_names):
            raise ScenarioError(
                f"{sc.path}: expected {len(self.coefficient_names)} coefficients "
                f"{self.coefficient_names}, got {coef.size}"
            )
        return np.array([*sc.start_m, psi, *target, *coef])

    def values(self, z_scaled: np.ndarray) -> dict[str, float]:
        """Decision variables in SI units by name."""
        return {n: float(v) for n, v in zip(self.names, np.asarray(z_scaled) * self.scale, strict=True)}
