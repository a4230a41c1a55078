"""Files of an operating-region sweep: CSV and/or NetCDF, heat map and the paper-style line plots."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt  # the Agg backend: symfish.infra.plots sets it on import
import numpy as np
from matplotlib.collections import PolyCollection

from symfish.infra.atomic import atomic_write_text
from symfish.infra.fileset import FileSet
from symfish.infra.labelled import check_formats, write_netcdf
from symfish.infra.plots import save
from symfish.model.band import fitted_band
from symfish.studies.ore_result import FAILED, NO_BEATS, NOT_STEADY, STATUS_MEANINGS, ORESweep

__all__ = ["write_sweep", "PAPER_PEAK"]


#: SPEC §7 published peak: 17.35 cm/s at TBF 1.1 Hz (and 17.3 cm/s at λ = 1.45).
PAPER_PEAK = {"speed_m_s": 0.1735, "f_hz": 1.1, "wavelength": 1.45}


def write_sweep(
    sweep: ORESweep, out_dir: Path, formats: Sequence[str] = ("csv",), *, model=None, command: str | None = None
) -> list[Path]:
    """Write ``ore.csv`` and/or ``ore.nc``, ``ore_map.png``, ``ore_lines.png`` as one set; return the paths.

    The CSV has one row per grid point (f, λ, speed, power, St, efficiency, and when known
    the steady rule's status word, servo saturation 0/1, the swim's length in s);
    the NetCDF file is :meth:`ORESweep.to_dataset` (``model`` and ``command``
    go into its provenance). On a calibrated ``model`` the map outlines its
    fitted tail-beat frequency band (:mod:`symfish.model.band`).
    """
    formats = check_formats(formats)
    with FileSet(out_dir, "ore") as fs:
        if "csv" in formats:
            atomic_write_text(fs.path("ore.csv"), _csv(sweep))
        if "nc" in formats:
            write_netcdf(sweep.to_dataset(model, command), fs.path("ore.nc"))
        _map(sweep, fs.path("ore_map.png"), model)
        _lines(sweep, fs.path("ore_lines.png"))
    return fs.paths


def _csv(sweep: ORESweep) -> str:
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    flags = sweep.status is not None
    w.writerow(
        ["f_hz", "wavelength_L", "speed_m_s", "mean_servo_power_W", "strouhal", "efficiency"]
        + (["status", "servo_saturated", "swim_s"] if flags else [])
    )
    zero = np.zeros_like(sweep.speed)
    extra = [zero if a is None else a for a in (sweep.power, sweep.strouhal, sweep.efficiency)]
    for i, lam in enumerate(sweep.wavelength_L):
        for j, f in enumerate(sweep.f_hz):
            more = (
                [
                    STATUS_MEANINGS[int(sweep.status[i, j])],
                    int(sweep.saturated[i, j]) if sweep.saturated is not None else 0,
                    f"{sweep.swim_s[i, j]:.6g}" if sweep.swim_s is not None else "",
                ]
                if flags
                else []
            )
            w.writerow(
                [f"{f:.6g}", f"{lam:.6g}", f"{sweep.speed[i, j]:.6g}", *(f"{a[i, j]:.6g}" for a in extra), *more]
            )
    return fh.getvalue()


def _mark_band(ax, model) -> None:  # noqa: ANN001 - a matplotlib Axes, a FishModel or None
    """Outline a calibrated model's fitted tail-beat frequency band on the map (nothing without one)."""
    band = fitted_band(model) if model is not None else None
    if band is not None and band.tail_beat_hz is not None:
        lo, hi = band.tail_beat_hz
        ax.axvspan(
            lo,
            hi,
            fill=False,
            hatch="//",
            ec="w",
            lw=1.2,
            label=f"calibrated band {lo:.2f}–{hi:.2f} Hz ({', '.join(band.recordings)})",
        )


def _map(sweep: ORESweep, path: Path, model=None) -> None:  # noqa: ANN001 - a FishModel or None
    fp, lp, up = sweep.peak()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    im = ax.pcolormesh(sweep.f_hz, sweep.wavelength_L, sweep.speed * 100, shading="auto")
    fig.colorbar(im, ax=ax, label="forward speed (cm/s)")
    _mark_band(ax, model)
    _marks(ax, sweep)
    ax.plot([fp], [lp], "w*", ms=12, label=f"peak {up * 100:.2f} cm/s at {fp:.2f} Hz, λ={lp:.2f} L")
    ax.set(
        xlabel="tail-beat frequency (Hz)",
        ylabel="propulsive wavelength λ (body lengths)",
        title=f"Operating region: {sweep.spec.family}",
    )
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    save(fig, path)


def _cells(sweep: ORESweep, mask: np.ndarray) -> list[tuple[float, float, float, float]]:
    """(x0, y0, width, height) of the grid cells where ``mask`` [λ, f] is set."""

    def edges(c: np.ndarray) -> np.ndarray:
        if c.size == 1:
            return np.array([c[0] - 0.5, c[0] + 0.5])
        mid = (c[1:] + c[:-1]) / 2
        return np.r_[2 * c[0] - mid[0], mid, 2 * c[-1] - mid[-1]]

    fe, le = edges(sweep.f_hz), edges(sweep.wavelength_L)
    return [(fe[j], le[i], fe[j + 1] - fe[j], le[i + 1] - le[i]) for i, j in zip(*np.nonzero(mask), strict=True)]


def _marks(ax, sweep: ORESweep) -> None:  # noqa: ANN001
    """Hatch the cells not steady (//), at f = 0 (..) and failed (xx); dot servo saturation."""
    if sweep.status is not None:
        for code, hatch, what in (
            (NOT_STEADY, "///", "not steady"),
            (NO_BEATS, "..", "f = 0: no beats"),
            (FAILED, "xx", "failed"),
        ):
            cells = _cells(sweep, sweep.status == code)
            if cells:  # one collection a status: a 50 × 50 map's hatching drawn as one artist, not a patch a cell
                boxes = [((x, y), (x + w, y), (x + w, y + h), (x, y + h)) for x, y, w, h in cells]
                ax.add_collection(
                    PolyCollection(boxes, facecolors="none", edgecolors="0.15", linewidths=0, hatch=hatch, label=what),
                    autolim=True,  # one limit update a collection (a 1 × N grid: pcolormesh spans no width)
                )
    if sweep.saturated is not None and sweep.saturated.any():
        i, j = np.nonzero(sweep.saturated)
        ax.plot(
            sweep.f_hz[j],
            sweep.wavelength_L[i],
            "o",
            ms=2,
            mfc="w",
            mec="k",
            mew=0.3,
            ls="none",
            label="servo saturated",
        )


def _lines(sweep: ORESweep, path: Path) -> None:
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    n_lam = len(sweep.wavelength_L)
    for i in np.linspace(0, n_lam - 1, min(5, n_lam)).astype(int):
        u = sweep.speed[i] * 100
        j = int(np.argmax(u))
        a1.plot(sweep.f_hz, u, label=f"λ = {sweep.wavelength_L[i]:.2f} L")
        a1.plot([sweep.f_hz[j]], [u[j]], "ko", ms=4)
    a1.set(xlabel="TBF (Hz)", ylabel="speed (cm/s)", title="speed vs TBF (peaks marked)")
    a1.legend(fontsize=8)
    for j in np.linspace(0, len(sweep.f_hz) - 1, min(6, len(sweep.f_hz))).astype(int)[1:]:
        u = sweep.speed[:, j] * 100
        i = int(np.argmax(u))
        a2.plot(sweep.wavelength_L, u, label=f"f = {sweep.f_hz[j]:.2f} Hz")
        a2.plot([sweep.wavelength_L[i]], [u[i]], "ko", ms=4)
    a2.set(xlabel="λ (body lengths)", ylabel="speed (cm/s)", title="speed vs wavelength")
    a2.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
