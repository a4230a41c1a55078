"""What the water gives a swim, as data: :class:`Water` (the generalised-force function, a 6-DOF
fish's link loads, the runtime coefficients' loads), built by :func:`symfish.swim.compose.swim_water`."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from symfish.swim.coefficient_loads import CoefficientLoads

__all__ = ["Water"]


@dataclass(frozen=True)
class Water:
    """A swim's water: ``hydro(q, q̇[, c]) → Q``; for the model's own water on a 6-DOF base
    ``links`` (:func:`symfish.water.hydro.build_link_water`); ``loads`` with runtime coefficients."""

    hydro: ca.Function
    links: ca.Function | None
    loads: CoefficientLoads | None
