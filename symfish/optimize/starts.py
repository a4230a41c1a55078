"""A multistart as a labelled Dataset: per start its start point, optimum, objective and status.

:func:`multistart_dataset` turns :func:`~symfish.optimize.solve.solve_starts`'s
runs into an :class:`xarray.Dataset` on dims ``start`` and ``parameter``
(the scenario's decision variables, SI): ``start_value`` and ``value``
(where IPOPT began and ended), ``objective``, ``status`` (IPOPT's return
status, or the error), ``success``, ``feasible``, ``iterations``, ``wall_s``,
``heading_rad``; a start that raised has NaN values and objective.
``symfish optimize --format nc`` saves it as ``multistart.nc``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from symfish.infra.labelled import provenance
from symfish.optimize.nlp import Problem
from symfish.optimize.solution import Solution
from symfish.waves import get_family

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["multistart_dataset", "variable_units"]

#: units of the decision variables that are not wave parameters
_OTHER_UNITS = {"gain": "1", "tail_beats": "1", "duration_s": "s"}
#: units of each objective (max-speed is minimised as −speed)
_OBJECTIVE_UNITS = {"path-length": "m", "time": "s", "energy": "J", "cost-of-transport": "1", "max-speed": "m s-1"}


def variable_units(problem: Problem) -> list[str]:
    """The SI unit of each decision variable (a wave parameter's from its family)."""
    wave = {p.name: p.unit for p in get_family(problem.scenario.wave).params}
    return [wave.get(n, _OTHER_UNITS.get(n, "1")) for n in problem.names]


def multistart_dataset(
    problem: Problem,
    runs: list[tuple[np.ndarray, float, Solution | str]],
    command: str | None = None,
    tol: float = 1e-5,
) -> xr.Dataset:
    """Every start of a multistart (see the module docstring), with units and provenance."""
    import xarray as xr

    sc, names = problem.scenario, list(problem.names)
    n, m = len(runs), len(names)
    start, value = np.full((n, m), np.nan), np.full((n, m), np.nan)
    objective, wall = np.full(n, np.nan), np.full(n, np.nan)
    iterations = np.zeros(n, dtype=np.int32)
    success, feasible = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    status, heading = [], np.zeros(n)
    for i, (z0, h, r) in enumerate(runs):
        start[i] = np.asarray(z0) * problem.scale
        heading[i] = h
        if isinstance(r, Solution):
            value[i] = [r.values[k] for k in names]
            objective[i], wall[i], iterations[i] = r.objective, r.wall_s, r.iterations
            success[i], feasible[i] = r.success, r.is_feasible(tol)
            status.append(r.status)
        else:
            status.append(r)
    units = variable_units(problem)
    P, S = ("start", "parameter"), ("start",)
    data = {
        "start_value": (P, start, {"units": "SI (see parameter_units)", "long_name": "start point"}),
        "value": (P, value, {"units": "SI (see parameter_units)", "long_name": "optimum from this start"}),
        "parameter_units": ("parameter", units, {"long_name": "unit of each decision variable"}),
        "objective": (S, objective, {"units": _OBJECTIVE_UNITS[sc.objective], "long_name": sc.objective}),
        "status": (S, status, {"long_name": "IPOPT return status (or the error)"}),
        "success": (S, success, {"units": "1", "long_name": "IPOPT reported success"}),
        "feasible": (S, feasible, {"units": "1", "long_name": f"every constraint holds within {tol:g}"}),
        "iterations": (S, iterations, {"units": "1", "long_name": "IPOPT iterations"}),
        "wall_s": (S, wall, {"units": "s", "long_name": "solve wall time"}),
        "heading_rad": (S, heading, {"units": "rad", "long_name": "start heading"}),
    }
    coords = {"start": ("start", np.arange(n, dtype=np.int32)), "parameter": ("parameter", names)}
    attrs = provenance(
        sc.model,
        command,
        study="multistart optimisation",
        scenario=sc.name,
        wave=sc.wave,
        seed=sc.seed,
        missing="NaN for a start that raised",
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)
