"""The figure of one free swim (``swim.png``): planar, or 3-D with its projections and attitude.

Planar: trajectory (COM and tail tip, equal axes), joint angles by name, head
speed. 6-DOF: the COM and tail-tip path in 3-D, its top (x–y) and side (x–z)
projections, joint angles, depth of the COM, and the head attitude (yaw ψ,
pitch θ, roll φ) against time.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt  # the Agg backend: symfish.infra.plots sets it on import
import numpy as np

from symfish.infra.plots import save

#: a :class:`~symfish.studies.free_swim.SwimReport` (typed loosely: that module imports this one)
SwimReport = Any

__all__ = ["swim_figure"]


def _joints(ax, rep: SwimReport) -> None:  # noqa: ANN001
    r = rep.result
    for i in range(r.tau.shape[1]):
        name = rep.model.joints[i].name if rep.model is not None else f"q{i + 1}"
        ax.plot(r.t, r.q[:, r.n_base + i], label=name)
    ax.set(xlabel="t (s)", ylabel="joint angle (rad)", title="joints")
    ax.legend(fontsize=8)


def swim_figure(rep: SwimReport, path: Path) -> Path:
    """Write the swim's figure (PNG) to ``path``."""
    if rep.result.n_base == 6:
        return _figure_3d(rep, path)
    r = rep.result
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(13, 3.8))
    a1.plot(r.com[:, 0], r.com[:, 1], label="COM")
    a1.plot(r.tip[:, 0], r.tip[:, 1], lw=0.5, label="tail tip")
    a1.set(xlabel="x (m)", ylabel="y (m)", title="trajectory")
    a1.set_aspect("equal", adjustable="datalim")  # equal axes; the panel keeps its size
    a1.legend(fontsize=8)
    _joints(a2, rep)
    a3.plot(r.t, np.hypot(r.dq[:, 0], r.dq[:, 1]))
    a3.set(
        xlabel="t (s)",
        ylabel="head speed (m/s)",
        title=f"U = {rep.metrics.mean_speed_m_s:.3f} m/s, St = {rep.metrics.strouhal:.2f}",
    )
    fig.tight_layout()
    return save(fig, path)


def _figure_3d(rep: SwimReport, path: Path) -> Path:
    r = rep.result
    fig = plt.figure(figsize=(14, 8))
    a3 = fig.add_subplot(2, 3, 1, projection="3d")
    top, side, joints = (fig.add_subplot(2, 3, k) for k in (2, 3, 4))
    depth, att = fig.add_subplot(2, 3, 5), fig.add_subplot(2, 3, 6)
    a3.plot(*r.com.T, label="COM")
    a3.plot(*r.tip.T, lw=0.4, label="tail tip")
    a3.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title="trajectory (3-D)")
    a3.legend(fontsize=7)
    for ax, (i, j), title in ((top, (0, 1), "top view (x–y)"), (side, (0, 2), "side view (x–z)")):
        ax.plot(r.com[:, i], r.com[:, j], label="COM")
        ax.plot(r.tip[:, i], r.tip[:, j], lw=0.4, label="tail tip")
        ax.set(xlabel="x (m)", ylabel="yz"[j // 2] + " (m)", title=title)
        ax.set_aspect("equal", adjustable="datalim")
    _joints(joints, rep)
    depth.plot(r.t, -r.com[:, 2])
    depth.invert_yaxis()
    depth.set(xlabel="t (s)", ylabel="depth −z (m)", title=f"COM depth; U = {rep.metrics.mean_speed_m_s:.3f} m/s")
    for k, name in enumerate(("yaw ψ", "pitch θ (+ nose down)", "roll φ")):
        att.plot(r.t, np.degrees(r.q[:, 3 + k]), lw=1, label=name)
    att.set(xlabel="t (s)", ylabel="angle (deg)", title="head attitude")
    att.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, path)
