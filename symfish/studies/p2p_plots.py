"""Plots of a point-to-point study: the planar top view, or the 3-D swim with its projections.

:func:`p2p_figure` draws a planar study as the trajectories seen from above,
and a 6-DOF study (COM paths with three columns) as six panels: the 3-D
trajectories, their top (x–y) and side (x–z, or y–z when the target lies more
along y) projections, depth against time
(every family), and the attitude (yaw ψ, pitch θ, roll φ) of the shortest
path's swim against time. Families that did not arrive are drawn dotted and
marked; the views are framed on every path (none is clipped).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt  # the Agg backend: symfish.infra.plots sets it on import
import numpy as np

from symfish.infra.plots import save

#: a :class:`~symfish.studies.p2p.P2PStudy` (typed loosely: that module imports this one)
P2PStudy = Any

__all__ = ["p2p_figure"]


def p2p_figure(study: P2PStudy, path: Path) -> Path:
    """Write the study's figure (PNG) to ``path``: planar or 3-D by the paths' columns."""
    if len(study.target) == 3:
        return _figure_3d(study, path)
    return _figure_planar(study, path)


def _arrived(study: P2PStudy, fam: str, xy: np.ndarray) -> bool:
    flags = {r.family: r.arrived for r in study.rows}
    return flags.get(fam, study.arrived.get(fam, bool(np.linalg.norm(xy[-1] - np.asarray(study.target)) < 1e-6)))


def _colours(n: int) -> np.ndarray:
    return plt.get_cmap("tab20")(np.linspace(0, 1, max(n, 2)))


def _frame(ax, pts: list[np.ndarray], cols: tuple[int, int]) -> None:  # noqa: ANN001
    """Axes limits around the given points (columns ``cols``), equal aspect."""
    p = np.vstack(pts)[:, list(cols)]
    lo, hi = p.min(axis=0), p.max(axis=0)
    pad = 0.08 * float(max(hi - lo)) + 0.01
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")  # the limits stay; the box adapts


def _figure_planar(study: P2PStudy, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 5))
    (sx, sy), (tx, ty) = study.start, study.target
    ax.plot([sx, tx], [sy, ty], "k--", lw=1, label="straight line")
    colours = _colours(len(study.paths))
    styles = ("-", "--", "-.", ":")
    box = [np.array([[sx, sy], [tx, ty]])]
    for n, (fam, xy) in enumerate(study.paths.items()):
        ok = _arrived(study, fam, xy)
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            styles[n % len(styles)] if ok else ":",
            color=colours[n],
            lw=1.2,
            label=fam if ok else f"{fam} (did not arrive)",
        )
        box.append(xy)
    ax.plot([sx], [sy], "ko")
    ax.plot([tx], [ty], "r*", ms=12)
    _frame(ax, box, (0, 1))  # every path, the ones that did not arrive too
    ax.set(xlabel="x (m)", ylabel="y (m)", title="Closed-loop point-to-point swims (COM)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return save(fig, path)


def _figure_3d(study: P2PStudy, path: Path) -> Path:
    fig = plt.figure(figsize=(14, 8.5))
    a3 = fig.add_subplot(2, 3, 1, projection="3d")
    top, side = fig.add_subplot(2, 3, 2), fig.add_subplot(2, 3, 3)
    depth, att = fig.add_subplot(2, 3, 4), fig.add_subplot(2, 3, (5, 6))
    s, g = np.asarray(study.start), np.asarray(study.target)
    line = np.vstack([s, g])
    colours = _colours(len(study.paths))
    box = [line]
    side_axis = 1 if abs(g[1] - s[1]) > abs(g[0] - s[0]) else 0  # the side seen across the swim
    for n, (fam, p) in enumerate(study.paths.items()):
        ok = _arrived(study, fam, p)
        style = dict(color=colours[n], lw=1.2, ls="-" if ok else ":")
        label = fam if ok else f"{fam} (did not arrive)"
        a3.plot(p[:, 0], p[:, 1], p[:, 2], **style, label=label)
        top.plot(p[:, 0], p[:, 1], **style)
        side.plot(p[:, side_axis], p[:, 2], **style)
        r = study.swims.get(fam)
        if r is not None:
            depth.plot(r.t, -r.com[:, 2], **style, label=label)
        box.append(p)
    for ax, cols in ((top, (0, 1)), (side, (side_axis, 2))):
        ax.plot(line[:, cols[0]], line[:, cols[1]], "k--", lw=1)
        ax.plot([s[cols[0]]], [s[cols[1]]], "ko")
        ax.plot([g[cols[0]]], [g[cols[1]]], "r*", ms=12)
        _frame(ax, box, cols)
    a3.plot(*line.T, "k--", lw=1, label="straight line")
    a3.scatter(*s, color="k")
    a3.scatter(*g, color="r", marker="*", s=120)
    a3.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title="3-D trajectories (COM)")
    a3.legend(fontsize=6, loc="upper left")
    top.set(xlabel="x (m)", ylabel="y (m)", title="top view (x–y)")
    side.set(xlabel="xy"[side_axis] + " (m)", ylabel="z (m, up)", title=f"side view ({'xy'[side_axis]}–z)")
    depth.axhline(-g[2], color="r", lw=0.8, ls="--", label="target depth")
    depth.set(xlabel="t (s)", ylabel="depth −z (m)", title="depth of the COM")
    depth.invert_yaxis()
    depth.legend(fontsize=6)
    best = study.best().family
    r = study.swims.get(best)
    if r is not None:
        for k, name in enumerate(("yaw ψ", "pitch θ (+ nose down)", "roll φ")):
            att.plot(r.t, np.degrees(r.q[:, 3 + k]), lw=1, label=name)
        att.legend(fontsize=8)
    att.set(xlabel="t (s)", ylabel="angle (deg)", title=f"head attitude, {best}")
    fig.suptitle(f"Closed-loop 3-D point-to-point swims: {tuple(study.start)} → {tuple(study.target)} m")
    fig.tight_layout()
    return save(fig, path)
