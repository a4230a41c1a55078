"""Matplotlib figures shared by the CLI and the notebooks (Agg backend, PNG files)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from symfish.compile.functions import Dynamics  # noqa: E402
from symfish.infra.atomic import atomic_write_bytes  # noqa: E402

__all__ = ["plot_poses", "save"]


def save(fig: plt.Figure, path: str | Path) -> Path:
    """Save a figure as PNG (creating the folder, atomically) and close it."""
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, dpi=120, bbox_inches="tight", metadata={"Software": None}, format="png")
    finally:
        plt.close(fig)
    return atomic_write_bytes(path, buffer.getvalue())  # an old plot is never left half-written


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
