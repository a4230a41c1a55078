"""Animations of a saved swim: the fish's links, its midline, the path so far, the target, the time.

:func:`animate_dataset` draws a swim Dataset (:func:`symfish.swim.track.swim_dataset`,
as saved by ``swim``/``p2p --format nc``) frame by frame in a fixed top view:
each link as its outline (a length × width rectangle about its centre — the
width is the link's extent across the flow, ``width_m``, the span where the
file has none — turned to its heading; the head link in :data:`HEAD_COLOUR`,
the others in :data:`BODY_COLOUR`), the midline through the joints, the centre
of mass's path so far, the target when the swim had one, and the time. A
6-DOF swim gets a side view (x–z) beside it: each link as its projected length
× span (its vertical extent), the COM's depth path and the target's depth. The
file gets the mode every other written file gets (0o666 & ~umask, :func:`symfish.infra.atomic.file_mode`). Frames are
``fps`` per simulated second (real time). A ``.gif`` is written by Pillow
(matplotlib's ``PillowWriter``), an ``.mp4`` by ffmpeg when it is installed.
:func:`animate_file` is ``symfish animate RESULT``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt  # the Agg backend: symfish.infra.plots sets it on import
import numpy as np
from matplotlib import animation
from matplotlib.patches import Polygon

from symfish.infra.atomic import file_mode
from symfish.infra.errors import BadValue, ExportError
from symfish.infra.guard import guarded
from symfish.infra.labelled import open_result
from symfish.model.bounds import LENGTH_M, RESULT_ANGLE_RAD, RESULT_POSITION_M, Bound

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["Animation", "animate_dataset", "animate_file", "default_suffix", "HEAD_COLOUR", "BODY_COLOUR", "MAX_FRAMES"]

MAX_FRAMES = 100_000  #: most frames an animation may have (1.9 h of swim at 15 frames/s)
HEAD_COLOUR = "#e6550d"  #: fill of the head link (orange)
BODY_COLOUR = "#3182bd"  #: fill of the other links (blue)


@dataclass(frozen=True)
class Animation:
    """What was written: the file, frames, pixel size, the sample index of each frame, and the
    axes' data → pixel map (origin top left, as in the image) of the drawn frames."""

    path: Path
    frames: int
    size_px: tuple[int, int]
    samples: np.ndarray
    to_pixels: object

    def pixel(self, x: float, y: float) -> tuple[float, float]:
        """Image (column, row) of world point (x, y) m."""
        return self.to_pixels(x, y)


def default_suffix() -> str:
    """``.mp4`` when ffmpeg is installed, else ``.gif``."""
    return ".mp4" if animation.writers.is_available("ffmpeg") else ".gif"


def _one_swim(ds: xr.Dataset, family: str | None) -> tuple[xr.Dataset, str]:
    if "family" not in ds.dims:
        return ds, str(ds.attrs.get("family", ""))
    names = [str(f) for f in ds["family"].values]
    if family is None:
        family = str(ds.attrs.get("shortest_path_family", names[0]))
    if family not in names:
        raise ExportError(f"family {family!r} is not in this result; it has {', '.join(names)}")
    one = ds.sel(family=family)
    n = int(one["n_samples"]) if "n_samples" in one else one.sizes["time_s"]
    return one.isel(time_s=slice(0, n)), family


_T, _TL, _L = ("time_s",), ("time_s", "link"), ("link",)
#: what a swim needs: variable → its dimensions and the bound of its values
_SWIM_VARIABLES = {
    "time_s": (_T, Bound(0.0, 1.0e6, "s", "11 days: no saved swim is longer")),
    "link_x": (_TL, RESULT_POSITION_M),
    "link_y": (_TL, RESULT_POSITION_M),
    "link_angle": (_TL, RESULT_ANGLE_RAD),
    "link_length": (_L, LENGTH_M),
    "link_span": (_L, LENGTH_M),
    "com_x": (_T, RESULT_POSITION_M),
    "com_y": (_T, RESULT_POSITION_M),
}


#: what a swim may have (a 6-DOF swim's side view, the links' widths): checked when present
_OPTIONAL = {
    "link_width": (_L, LENGTH_M),
    "link_z": (_TL, RESULT_POSITION_M),
    "link_elevation": (_TL, RESULT_ANGLE_RAD),
    "com_z": (_T, RESULT_POSITION_M),
}


def _check_swim(one: xr.Dataset, file: str) -> None:
    """ExportError naming the variable when a (possibly corrupted) swim cannot be drawn."""

    def bad(name: str, value: object, allowed: str) -> ExportError:
        return ExportError(f"{file}: not a swim that can be animated", [BadValue(name, value, allowed, file)])

    for name, (dims, bound) in {**_SWIM_VARIABLES, **_OPTIONAL}.items():
        if name not in one.variables:
            if name in _OPTIONAL:
                continue
            raise bad(name, None, "a variable of every swim result")
        v = one[name]
        if v.dims != dims or v.dtype.kind not in "fiu":
            raise bad(name, f"{v.dtype} on {v.dims}", f"numbers on {dims}")
        values = v.values.astype(float)
        outside = ~(np.isfinite(values) & (values >= bound.lo) & (values <= bound.hi))
        if outside.any():
            raise bad(name, float(values[outside][0]), f"each {bound.text()}")
    t = one["time_s"].values
    if t.size < 1 or one.sizes["link"] < 1 or np.any(np.diff(t) <= 0):
        raise bad("time_s", f"{t.size} samples, {one.sizes['link']} links", "increasing times, one link or more")
    if np.any(one["link_length"].values <= 0):
        raise bad("link_length", one["link_length"].values.tolist(), "positive lengths")
    for key in ("target_x_m", "target_y_m"):
        value = one.attrs.get(key, 0.0)
        if not (isinstance(value, int | float | np.number) and RESULT_POSITION_M.holds(float(value))):
            raise bad(key, value, RESULT_POSITION_M.text())


def _outline(x: float, y: float, angle: float, length: float, span: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    u = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]]) * [length, span]
    return np.c_[x + u[:, 0] * c - u[:, 1] * s, y + u[:, 0] * s + u[:, 1] * c]


def _limits(lx: np.ndarray, ly: np.ndarray, reach: float, target: tuple[float, float] | None):
    xs, ys = [lx.min() - reach, lx.max() + reach], [ly.min() - reach, ly.max() + reach]
    if target is not None:
        xs += [target[0] - reach / 2, target[0] + reach / 2]
        ys += [target[1] - reach / 2, target[1] + reach / 2]
    return (min(xs), max(xs)), (min(ys), max(ys))


def _patches(ax, n: int) -> list[Polygon]:  # noqa: ANN001
    return [
        ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, ec="k", lw=0.5, fc=HEAD_COLOUR if k == 0 else BODY_COLOUR))
        for k in range(n)
    ]


def _side_view(one: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(link z (N×n, m), side-view angle in the x–z plane (rad), elevation (rad))."""
    h, e = one["link_angle"].values, one["link_elevation"].values
    return one["link_z"].values, np.arctan2(np.sin(e), np.cos(e) * np.cos(h)), e


def _side_axes(ax, one: xr.Dataset, side, length: np.ndarray, xlim):  # noqa: ANN001, ANN202
    """Set up the x–z side view; the function that draws sample s into it."""
    lz, angle, e = side
    lx, la = one["link_x"].values, one["link_angle"].values
    side_len = length * np.hypot(np.cos(e) * np.cos(la), np.sin(e))
    span = one["link_span"].values
    cz = one["com_z"].values if "com_z" in one else lz.mean(axis=1)
    reach = float(length.max())
    zs = [lz.min() - reach, lz.max() + reach]
    if "target_z_m" in one.attrs and one.attrs["target_z_m"] is not None:
        tz = float(one.attrs["target_z_m"])
        zs += [tz - reach / 2, tz + reach / 2]
        ax.axhline(tz, color="red", lw=0.8, ls="--", label="target depth")
    ax.set(xlim=xlim, ylim=(min(zs), max(zs)), aspect="equal", xlabel="x (m)", ylabel="z (m, up)", title="side (x–z)")
    ax.set_autoscale_on(False)
    (path,) = ax.plot([], [], "-", color="0.55", lw=1, label="COM path")
    links = _patches(ax, len(length))
    ax.legend(loc="lower right", fontsize=7)
    cx = one["com_x"].values

    def draw(s: int) -> None:
        for k, patch in enumerate(links):
            patch.set_xy(_outline(lx[s, k], lz[s, k], angle[s, k], side_len[s, k], span[k]))
        path.set_data(cx[: s + 1], cz[: s + 1])

    return draw


def animate_dataset(
    ds: xr.Dataset,
    path: str | Path,
    *,
    family: str | None = None,
    fps: float = 15.0,
    size_in: tuple[float, float] = (6.4, 4.8),
    dpi: int = 100,
) -> Animation:
    """Animate one swim of ``ds`` (``family`` of a p2p result, default its shortest path) into ``path``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ExportError(f"animation {str(path)!r}: the file must end in .gif or .mp4")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ExportError(f"animation {str(path)!r}: MP4 needs ffmpeg, which is not installed; write a .gif instead")
    one, label = _one_swim(ds, family)
    _check_swim(one, repr(str(ds.encoding.get("source", "the dataset"))))
    t = one["time_s"].values
    if not (np.isfinite(fps) and fps > 0) or t[-1] * fps >= MAX_FRAMES:
        raise ExportError(
            f"animation {str(path)!r}: {t[-1]:.6g} s at {fps:g} frames/s",
            [BadValue("frames", f"{t[-1] * fps:.6g}", f"fps > 0 and at most {MAX_FRAMES} frames")],
        )
    lx, ly, la = (one[k].values for k in ("link_x", "link_y", "link_angle"))
    length = one["link_length"].values
    width = one["link_width"].values if "link_width" in one else one["link_span"].values
    side = _side_view(one) if "link_z" in one else None
    top_len = length * np.cos(side[2]) if side is not None else np.broadcast_to(length, la.shape)
    cx, cy = one["com_x"].values, one["com_y"].values
    target = (float(one.attrs["target_x_m"]), float(one.attrs["target_y_m"])) if "target_x_m" in one.attrs else None
    samples = np.searchsorted(t, np.arange(0.0, t[-1] + 1e-9, 1.0 / fps))
    samples = np.minimum(samples, len(t) - 1)
    if side is None:
        fig, ax = plt.subplots(figsize=size_in, dpi=dpi)
    else:
        fig, (ax, ax_side) = plt.subplots(1, 2, figsize=(size_in[0] * 1.8, size_in[1]), dpi=dpi)
    xlim, ylim = _limits(lx, ly, float(length.max()), target)
    ax.set(
        xlim=xlim,
        ylim=ylim,
        aspect="equal",
        xlabel="x (m)",
        ylabel="y (m)",
        title=f"{one.attrs.get('model', 'fish')}: {label}".rstrip(": ") + (" — top" if side else ""),
    )
    ax.set_autoscale_on(False)
    (path_line,) = ax.plot([], [], "-", color="0.55", lw=1, label="COM path")
    (mid_line,) = ax.plot([], [], "k-", lw=1, label="midline")
    links = _patches(ax, len(length))
    if target is not None:
        ax.plot(*target, marker="*", color="red", ms=12, ls="none", label="target")
    clock = ax.text(0.02, 0.95, "", transform=ax.transAxes, va="top")
    ax.legend(loc="lower right", fontsize=7)
    draw_side = _side_axes(ax_side, one, side, length, xlim) if side is not None else None
    fig.tight_layout()

    def draw(i: int) -> None:
        s = samples[i]
        for k, patch in enumerate(links):
            patch.set_xy(_outline(lx[s, k], ly[s, k], la[s, k], top_len[s, k], width[k]))
        ends = np.c_[lx[s] - np.cos(la[s]) * top_len[s] / 2, ly[s] - np.sin(la[s]) * top_len[s] / 2]
        nose = [lx[s, 0] + np.cos(la[s, 0]) * top_len[s, 0] / 2, ly[s, 0] + np.sin(la[s, 0]) * top_len[s, 0] / 2]
        mid = np.vstack([nose, ends])
        mid_line.set_data(mid[:, 0], mid[:, 1])
        path_line.set_data(cx[: s + 1], cy[: s + 1])
        clock.set_text(f"t = {t[s]:5.2f} s")
        if draw_side is not None:
            draw_side(s)

    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
    height = fig.bbox.height

    def to_pixels(x: float, y: float) -> tuple[float, float]:
        px, py = ax.transData.transform((x, y))
        return float(px), float(height - py)

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        with writer.saving(fig, tmp, dpi):
            for i in range(len(samples)):
                draw(i)
                writer.grab_frame()  # one full draw per frame
        os.chmod(tmp, file_mode(path))  # mkstemp made it 0600
        os.replace(tmp, path)
    except OSError as exc:
        raise ExportError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        plt.close(fig)
    size = (int(round(fig.bbox.width)), int(round(height)))
    return Animation(path, len(samples), size, samples, to_pixels)


def animate_file(
    result: str | Path, out: str | Path | None = None, *, family: str | None = None, fps: float = 15.0
) -> Animation:
    """``symfish animate RESULT``: animate a saved swim/p2p NetCDF result (default out: beside it)."""
    src = Path(result)
    ds = open_result(src)
    if "link_x" not in ds:
        raise ExportError(f"{str(src)!r} holds no swim (no link poses): animate a swim.nc or p2p.nc")
    ds.encoding["source"] = str(src)
    target = (
        Path(out) if out is not None else src.with_name(src.stem + (f"_{family}" if family else "") + default_suffix())
    )
    with guarded(ExportError, repr(str(src)), "a swim that can be animated"):  # whatever slipped past the checks
        return animate_dataset(ds, target, family=family, fps=fps)
