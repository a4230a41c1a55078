"""What an operating-region sweep is and produces: its spec, its grid of metrics, its Dataset.

Kept apart from the computation (:mod:`symfish.swim.ore`) and the files
(:mod:`symfish.swim.ore_plots`) so that both import this and neither imports
the other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from symfish.labelled import provenance, var
from symfish.waves import DEFAULT_WAVE

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["SweepSpec", "ORESweep", "combine_sweeps"]


@dataclass(frozen=True)
class SweepSpec:
    """What every grid point shares: model, family, envelope, swim length (s), step (s)."""

    model: str = "paper_fish"
    family: str = DEFAULT_WAVE.family
    params: tuple[tuple[str, float], ...] = tuple(
        (k, v) for k, v in DEFAULT_WAVE.params.items() if k != "f")
    tail_amplitude_L: float | None = None
    duration_s: float = 10.0
    measure_s: float = 4.0
    dt_s: float = 0.01
    output_dt_s: float = 0.1
    chunk: int = 50


@dataclass(frozen=True)
class ORESweep:
    """Metrics at ``wavelength_L[i]`` (body lengths) and ``f_hz[j]`` (Hz), arrays [i, j].

    Over the last ``measure_s`` of every swim: ``speed`` (m/s, net COM
    displacement / time), ``power`` (W, mean positive servo power),
    ``strouhal`` (1, f·A/U with A the tail tip's peak-to-peak excursion),
    ``efficiency`` (1, Lighthill's (1 + U/c)/2, c = f λ). Power comes from the
    servo work integrated at the simulation rate, excursion from samples every
    ``spec.output_dt_s``; ``spec.dt_s`` bounds the step (``meta`` holds the step used). A point that does not swim
    (f = 0 or U ≈ 0) has St = η = 0. ``files``: what was written.
    """

    f_hz: np.ndarray
    wavelength_L: np.ndarray
    speed: np.ndarray
    spec: SweepSpec
    meta: dict = field(default_factory=dict, compare=False)
    power: np.ndarray | None = None
    strouhal: np.ndarray | None = None
    efficiency: np.ndarray | None = None
    files: tuple[Path, ...] = field(default=(), compare=False)

    def peak(self) -> tuple[float, float, float]:
        """(f Hz, λ body lengths, U m/s) of the fastest grid point."""
        i, j = np.unravel_index(int(np.argmax(self.speed)), self.speed.shape)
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
                ("efficiency", self.efficiency, "1", "Lighthill's Froude efficiency (1 + U/c)/2")):
            if values is not None:
                data[name] = var(dims, values.T, units, long)
        s = self.spec
        coords = {"frequency_hz": ("frequency_hz", self.f_hz, {"units": "Hz",
                                                               "long_name": "tail-beat frequency"}),
                  "wavelength_L": ("wavelength_L", self.wavelength_L,
                                   {"units": "body lengths", "long_name": "propulsive wavelength"}),
                  "family": ((), s.family, {"long_name": "wave family"})}
        attrs = provenance(model, command, study="operating-region sweep", model_name=s.model,
                           tail_amplitude_L=s.tail_amplitude_L, duration_s=s.duration_s,
                           measure_s=s.measure_s, dt_s=s.dt_s, output_dt_s=s.output_dt_s,
                           wave_params=repr(dict(s.params)))
        return xr.Dataset(data, coords=coords, attrs=attrs)


def combine_sweeps(sweeps: list[ORESweep], model=None, command: str | None = None) -> xr.Dataset:
    """Sweeps of several families over one grid, stacked along a ``family`` dimension."""
    import xarray as xr

    return xr.concat([s.to_dataset(model, command) for s in sweeps], dim="family",
                     combine_attrs="drop_conflicts")
