"""What an operating-region sweep is and produces: its spec, its grid of metrics, its Dataset.

Kept apart from the computation (:mod:`symfish.studies.ore`) and the files
(:mod:`symfish.studies.ore_plots`) so that both import this and neither imports
the other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from symfish.infra.labelled import provenance, var
from symfish.swim.options import SweepSpec

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "edge_note",
    "ORESweep",
    "combine_sweeps",
    "STEADY",
    "NOT_STEADY",
    "NO_BEATS",
    "FAILED",
    "STATUS_MEANINGS",
    "status_summary",
]

#: cell status codes (the NetCDF ``status`` variable): steady by :mod:`symfish.swim.steady` ...
STEADY = 1
#: ... not steady within ``max_duration_s`` ...
NOT_STEADY = 0
#: ... the rule does not apply: f = 0, no beats (no motion, not a steady speed) ...
NO_BEATS = -1
#: ... the swim diverged (``ORESweep.failures`` says where and why; its numbers are 0)
FAILED = -2
STATUS_MEANINGS = {STEADY: "steady", NOT_STEADY: "not steady", NO_BEATS: "no beats (f = 0)", FAILED: "failed"}


@dataclass(frozen=True)
class ORESweep:
    """Metrics at ``wavelength_L[i]`` (body lengths) and ``f_hz[j]`` (Hz), arrays [i, j].

    Over the last ``measure_s`` of every swim: ``speed`` (m/s, net COM
    displacement / time), ``power`` (W, mean positive servo power),
    ``strouhal`` (1, f·A/U with A the tail tip's peak-to-peak excursion),
    ``efficiency`` (1, Lighthill's (1 + U/c)/2, c = f λ). Power comes from the
    servo work integrated at the simulation rate, excursion from samples every
    ``spec.output_dt_s``; ``spec.dt_s`` bounds the step (``meta`` holds the step used). A point that does not swim
    (f = 0 or U ≈ 0), or is not steady, has St = η = 0. ``status`` (int8: the codes
    :data:`STEADY`, :data:`NOT_STEADY`, :data:`NO_BEATS`, :data:`FAILED`), ``saturated``
    (some servo's drive at full in the measured beats' samples), ``swim_s`` (how long each
    cell swam, s), ``failures`` (one line per failed cell: where, when, the state).
    ``files``: what was written.
    """

    f_hz: np.ndarray
    wavelength_L: np.ndarray
    speed: np.ndarray
    spec: SweepSpec
    meta: dict = field(default_factory=dict, compare=False)
    power: np.ndarray | None = None
    strouhal: np.ndarray | None = None
    efficiency: np.ndarray | None = None
    status: np.ndarray | None = None
    saturated: np.ndarray | None = None
    swim_s: np.ndarray | None = None
    failures: tuple[str, ...] = ()
    files: tuple[Path, ...] = field(default=(), compare=False)

    def peak(self) -> tuple[float, float, float]:
        """(f Hz, λ body lengths, U m/s) of the fastest steady grid point (of any point when
        no status is known or none is steady)."""
        speed = self.speed
        if self.status is not None and (self.status == STEADY).any():
            speed = np.where(self.status == STEADY, self.speed, -np.inf)
        i, j = np.unravel_index(int(np.argmax(speed)), speed.shape)
        return float(self.f_hz[j]), float(self.wavelength_L[i]), float(self.speed[i, j])

    def to_dataset(self, model=None, command: str | None = None) -> xr.Dataset:
        """The grid as an xarray Dataset on dims (``frequency_hz``, ``wavelength_L``).

        ``family`` is a scalar coordinate (:func:`combine_sweeps` stacks several
        sweeps along it); ``model`` (a FishModel) adds its SHA-256 to the
        provenance attributes.
        """
        import xarray as xr

        dims = ("frequency_hz", "wavelength_L")
        data = {"speed": var(dims, self.speed.T, "m s-1", "forward speed of the centre of mass")}
        for name, values, units, long in (
            ("mean_servo_power", self.power, "W", "mean positive servo power"),
            ("strouhal", self.strouhal, "1", "Strouhal number f A / U"),
            ("efficiency", self.efficiency, "1", "Lighthill's Froude efficiency (1 + U/c)/2"),
        ):
            if values is not None:
                data[name] = var(dims, values.T, units, long)
        if self.status is not None:
            data["status"] = var(
                dims,
                self.status.T.astype(np.int8),
                "1",
                "steady rule: " + ", ".join(f"{k} {v}" for k, v in STATUS_MEANINGS.items()),
            )
        if self.saturated is not None:
            data["servo_saturated"] = var(
                dims, self.saturated.T.astype(np.int8), "1", "a servo drive at full in the measured beats (1)"
            )
        if self.swim_s is not None:
            data["swim_s"] = var(dims, self.swim_s.T, "s", "length of the swim")
        s = self.spec
        coords = {
            "frequency_hz": ("frequency_hz", self.f_hz, {"units": "Hz", "long_name": "tail-beat frequency"}),
            "wavelength_L": (
                "wavelength_L",
                self.wavelength_L,
                {"units": "body lengths", "long_name": "propulsive wavelength"},
            ),
            "family": ((), s.family, {"long_name": "wave family"}),
        }
        attrs = provenance(
            model,
            command,
            study="operating-region sweep",
            model_name=s.model,
            tail_amplitude_L=s.tail_amplitude_L,
            duration_s=s.duration_s,
            max_duration_s=s.max_duration_s,
            measure_s=s.measure_s,
            dt_s=s.dt_s,
            output_dt_s=s.output_dt_s,
            wave_params=repr(dict(s.params)),
        )
        if self.failures:
            attrs["failed_cells"] = "\n".join(self.failures)
        return xr.Dataset(data, coords=coords, attrs=attrs)


def combine_sweeps(sweeps: list[ORESweep], model=None, command: str | None = None) -> xr.Dataset:
    """Sweeps of several families over one grid, stacked along a ``family`` dimension."""
    import xarray as xr

    return xr.concat([s.to_dataset(model, command) for s in sweeps], dim="family", combine_attrs="drop_conflicts")


def status_summary(sweep: ORESweep) -> str:
    """``"N steady, N not steady within S s (hatched), …"``: the cells by the steady rule."""
    if sweep.status is None:
        return "steady rule not applied"
    n = {k: int((sweep.status == k).sum()) for k in (STEADY, NOT_STEADY, NO_BEATS, FAILED)}
    parts = [
        f"{n[STEADY]} steady",
        f"{n[NOT_STEADY]} not steady within {sweep.spec.max_duration_s:g} s (hatched)",
        f"{n[NO_BEATS]} at f = 0 (no beats)",
    ]
    if n[FAILED]:
        parts.append(f"{n[FAILED]} failed")
    sat = int(sweep.saturated.sum()) if sweep.saturated is not None else 0
    return (
        f"cells: {', '.join(parts)}; servo saturated in {sat} (dotted); "
        f"swims of {sweep.swim_s.min():.3g}–{sweep.swim_s.max():.3g} s"
    )


def edge_note(sweep: ORESweep) -> str:
    """``" — on the edge of the grid (…)"`` when the fastest point is on a grid boundary."""
    f, lam, _ = sweep.peak()
    i, j = int(np.flatnonzero(sweep.wavelength_L == lam)[0]), int(np.flatnonzero(sweep.f_hz == f)[0])
    sides = []
    if sweep.f_hz.size > 1 and j in (0, sweep.f_hz.size - 1):
        sides.append("frequency")
    if sweep.wavelength_L.size > 1 and i in (0, sweep.wavelength_L.size - 1):
        sides.append("wavelength")
    if not sides:
        return ""
    return f" — on the edge of the grid ({' and '.join(sides)} range): the true peak may lie outside it"
