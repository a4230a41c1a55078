"""The midline figure of a 3-D chain: top view (x, y) and side view (x, z) with the fitted chain.

Wave frame as in :mod:`symfish.gait.spatial`: x from the nose, y to the
fish's right, z up (m). A planar wave on a chain with pitch joints shows a
flat side view.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from symfish.gait.fit3d import chain_points_3d
from symfish.gait.gait import Gait
from symfish.gait.spatial import SpatialChain
from symfish.infra.plots import save  # also selects the Agg backend
from symfish.waves import Wave

__all__ = ["plot_midline_3d", "snapshot_indices"]


def snapshot_indices(wave: Wave, gait: Gait, snapshots: int) -> np.ndarray:
    """Sample indices of ``snapshots`` instants evenly spread over the first period."""
    period = wave.period if wave.frequency_hz is not None else gait.duration_s
    count = max(1, min(snapshots, gait.n_samples))
    idx = np.unique(np.searchsorted(gait.t, np.arange(count) * period / count))
    return idx[idx < gait.n_samples]


def plot_midline_3d(
    name: str, chain: SpatialChain, wave: Wave, gait: Gait, path: str | Path, snapshots: int = 6
) -> Path:
    """Top and side views of the midline (thin) and the fitted chain (dots) at a few instants."""
    idx = snapshot_indices(wave, gait, snapshots)
    t = gait.t[idx]
    pts = chain_points_3d(chain, gait.q[idx])
    x = np.linspace(0.0, wave.L, 200)
    fig, (top, side) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, idx.size))
    for k, colour in enumerate(colours):
        h_y, h_z = wave.components(x, t[k])
        for ax, h, row in ((top, h_y, 1), (side, h_z, 2)):
            ax.plot(x, h, "-", color=colour, lw=1.0, alpha=0.7)
            ax.plot(pts[k, 0], pts[k, row], "o-", color=colour, ms=4, lw=2.0, label=f"t = {t[k]:.3f} s")
    top.set(
        ylabel="lateral h_y (m, to the right)",
        title=f"{name}, {wave.family}: top view; max residual {1e3 * gait.max_residual_m:.2f} mm",
    )
    side.set(xlabel="x from the nose (m)", ylabel="vertical h_z (m, up)", title="side view")
    top.legend(fontsize=7, loc="upper left")
    for ax in (top, side):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, path)
