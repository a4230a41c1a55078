"""Figures of a model's compiled dynamics: :func:`plot_poses` (the chain seen from above at several poses)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from symfish.compile.functionset import Dynamics
from symfish.infra.plots import plt, save

__all__ = ["plot_poses"]


def plot_poses(
    dyn: Dynamics, nose_m: float, poses: Sequence[np.ndarray], path: str | Path, labels: Sequence[str] | None = None
) -> Path:
    """Top view of the fish chain at several poses ``q`` (nq each); head nose at ``nose_m`` in frame 0."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, q in enumerate(poses):
        origin, rotation, com, _ = (np.array(a) for a in dyn.link_poses(q))
        head_x = rotation[:, 0]
        nose = origin[:, 0] + nose_m * head_x
        pts = np.column_stack([nose, origin])
        label = labels[k] if labels else f"q = {np.round(q[dyn.n_base :], 2)}"
        (line,) = ax.plot(pts[0], pts[1], "-o", ms=3, label=label)
        ax.plot(com[0], com[1], "x", color=line.get_color())
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{dyn.model_name}: chain at {len(poses)} poses (× = link COM)")
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    return save(fig, path)
