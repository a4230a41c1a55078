"""What the point-to-point study gives: a row per family, the study with its trajectories, the paper's figures.

:class:`P2PRow` (one family's swim) and :class:`P2PStudy` (the rows, the paths,
every swim and its labelled :meth:`~P2PStudy.to_dataset`) are made by
:func:`symfish.studies.p2p.run_p2p`; :data:`PAPER_DEVIATION_PERCENT` and
:data:`PAPER_PI_PERCENT` are SPEC §6's published values for the side-by-side table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from symfish.infra.labelled import provenance
from symfish.model.fish import FishModel
from symfish.swim.options import BASELINE
from symfish.swim.simulate import SwimResult
from symfish.swim.track import LinkTrack, swim_dataset

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["P2PRow", "P2PStudy", "PAPER_DEVIATION_PERCENT", "PAPER_PI_PERCENT"]

#: SPEC §6 published deviations from the shortest path (%), for the side-by-side table.
PAPER_DEVIATION_PERCENT = {
    "lh-cubic": 1.2,
    "lh-quadratic": 1.22,
    "oscillating-sine": 1.25,
    "sinc": 1.27,
    "dirichlet": 1.28,
    "anguilliform": 1.24,
    "nurbs-cubic": 3.44,
    "nurbs-quadratic": 4.19,
}
#: SPEC §6 published performance indices (%).
PAPER_PI_PERCENT = {"lh-cubic": 17.94, "lh-quadratic": 16.32, "anguilliform": 14.7}


@dataclass(frozen=True)
class P2PRow:
    """One family's swim: lengths in m, times in s, energy in J, percentages in %.

    ``mean_speed_m_s`` is the manoeuvre's net displacement over its time (no steady
    claim); ``cruise_speed_m_s`` the steady speed by :mod:`symfish.swim.steady`, only
    where the swim reached steady swimming (else None). A family whose swim failed
    has ``failure`` (the reason, with the time and state), ``time_s`` the last good
    sample's time and None for what it did not swim.
    """

    family: str
    arrived: bool
    time_s: float
    path_length_m: float
    deviation_percent: float | None
    pi_percent: float | None
    pi_time_percent: float | None
    energy_J: float
    cost_of_transport: float
    mean_speed_m_s: float
    closest_m: float
    paper_deviation_percent: float | None
    paper_pi_percent: float | None
    cruise_speed_m_s: float | None = None
    failure: str | None = None


#: units of the P2PRow fields in the Dataset (booleans and names have none)
_ROW_UNITS = {
    "time_s": "s",
    "path_length_m": "m",
    "deviation_percent": "%",
    "pi_percent": "%",
    "pi_time_percent": "%",
    "energy_J": "J",
    "cost_of_transport": "1",
    "mean_speed_m_s": "m s-1",
    "closest_m": "m",
    "paper_deviation_percent": "%",
    "paper_pi_percent": "%",
    "arrived": "1",
    "cruise_speed_m_s": "m s-1",
}


@dataclass(frozen=True)
class P2PStudy:
    """The table (one row per family), the trajectories (COM, N×2 m; N×3 on a 6-DOF base) and the set-up.

    ``swims``, ``tracks`` and ``arrived`` (every family's sampled swim, link
    poses and arrival, baseline included) feed :meth:`to_dataset` and the animation; ``files``
    lists what was written.
    """

    rows: tuple[P2PRow, ...]
    paths: dict[str, np.ndarray]
    start: tuple[float, ...]
    target: tuple[float, ...]
    straight_m: float
    swims: dict[str, SwimResult] = field(default_factory=dict, compare=False, repr=False)
    tracks: dict[str, LinkTrack] = field(default_factory=dict, compare=False, repr=False)
    model: FishModel | None = field(default=None, compare=False, repr=False)
    arrived: dict[str, bool] = field(default_factory=dict, compare=False, repr=False)
    files: tuple[Path, ...] = field(default=(), compare=False)
    baseline: str | None = BASELINE

    def row(self, family: str) -> P2PRow:
        """The row of one family."""
        return next(r for r in self.rows if r.family == family)

    def best(self) -> P2PRow:
        """The arrived family with the shortest path (of those that swam, if none arrived)."""
        swam = [r for r in self.rows if r.failure is None] or list(self.rows)
        arrived = [r for r in swam if r.arrived] or swam
        return min(arrived, key=lambda r: r.path_length_m if r.path_length_m is not None else np.inf)

    @property
    def failed(self) -> tuple[P2PRow, ...]:
        """The rows whose swim failed (the baseline's included)."""
        return tuple(r for r in self.rows if r.failure is not None)

    def to_dataset(self, command: str | None = None) -> xr.Dataset:
        """Every family's swim on (``family``, ``time_s``, ``link``, ``joint``) plus the table per family.

        Table fields are variables on ``family`` (``time_s`` of the table is
        ``time_to_target_s``; None → NaN); the baseline family has only its swim.
        """
        attrs = provenance(
            self.model,
            command,
            study="point-to-point",
            baseline=self.baseline or "none",
            failed_families="\n".join(f"{r.family}: {r.failure}" for r in self.rows if r.failure) or None,
            start_x_m=self.start[0],
            start_y_m=self.start[1],
            target_x_m=self.target[0],
            target_y_m=self.target[1],
            start_z_m=self.start[2] if len(self.start) > 2 else None,
            target_z_m=self.target[2] if len(self.target) > 2 else None,
            straight_m=self.straight_m,
            shortest_path_family=self.best().family,
        )
        ds = swim_dataset(self.swims, self.tracks, attrs)
        fams = list(ds["family"].values)
        for name, units in _ROW_UNITS.items():
            col = np.full(len(fams), np.nan)
            for r in (r for r in self.rows if r.family in fams):
                v = getattr(r, name)
                col[fams.index(r.family)] = np.nan if v is None else float(v)
            key = "time_to_target_s" if name == "time_s" else name
            if name == "arrived":
                col = np.array([bool(self.arrived.get(f, False)) for f in fams])
            ds[key] = ("family", col, {"units": units, "long_name": name.replace("_", " ")})
        ds["path_length_m"].attrs["long_name"] = "COM path length, closed to the target on arrival"
        return ds
