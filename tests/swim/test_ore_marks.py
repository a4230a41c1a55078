"""The ORE map's marks: one hatched collection per cell status, each holding exactly that status's cells."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PolyCollection

from symfish.studies.ore_plots import _marks
from symfish.studies.ore_result import FAILED, NO_BEATS, NOT_STEADY, STEADY, ORESweep, SweepSpec

F, LAM = np.array([0.0, 1.0, 2.0, 3.0]), np.array([1.0, 1.5, 2.0])


def test_each_status_is_one_hatched_collection_of_its_cells() -> None:
    status = np.full((3, 4), STEADY, dtype=np.int8)
    status[:, 0] = NO_BEATS
    status[0, 1] = status[2, 1] = NOT_STEADY
    status[1, 3] = FAILED
    sweep = ORESweep(F, LAM, np.ones((3, 4)), SweepSpec(), status=status)
    fig, ax = plt.subplots()
    try:
        _marks(ax, sweep)
        marks = {c.get_label(): c for c in ax.collections if isinstance(c, PolyCollection)}
        assert set(marks) == {"not steady", "f = 0: no beats", "failed"}
        assert {k: c.get_hatch() for k, c in marks.items()} == {
            "not steady": "///",
            "f = 0: no beats": "..",
            "failed": "xx",
        }
        # cell edges halfway between the grid points (the outer ones mirrored): f 1 spans 0.5–1.5, λ 1.0 0.75–1.25
        corners = {
            k: sorted(tuple(np.round(p.vertices.min(axis=0), 9)) for p in c.get_paths()) for k, c in marks.items()
        }
        assert corners["f = 0: no beats"] == [(-0.5, 0.75), (-0.5, 1.25), (-0.5, 1.75)]
        assert corners["not steady"] == [(0.5, 0.75), (0.5, 1.75)]
        assert corners["failed"] == [(2.5, 1.25)]
        far = marks["failed"].get_paths()[0].vertices.max(axis=0)
        np.testing.assert_allclose(far, [3.5, 1.75])
        handles, labels = ax.get_legend_handles_labels()  # each status once in the legend
        assert sorted(labels) == ["f = 0: no beats", "failed", "not steady"]
    finally:
        plt.close(fig)


def test_no_collection_for_a_status_no_cell_has() -> None:
    sweep = ORESweep(F, LAM, np.ones((3, 4)), SweepSpec(), status=np.full((3, 4), STEADY, dtype=np.int8))
    fig, ax = plt.subplots()
    try:
        _marks(ax, sweep)
        assert not [c for c in ax.collections if isinstance(c, PolyCollection)]
    finally:
        plt.close(fig)


def test_a_one_frequency_grid_keeps_its_hatched_cells_in_view() -> None:
    """One frequency: pcolormesh's mesh has no width, so the hatched cells (half-way to a mirrored
    neighbour: ±0.5 Hz) set the axes' x limits, as the per-cell patches they replaced did."""
    status = np.array([[NOT_STEADY], [STEADY]], dtype=np.int8)
    sweep = ORESweep(np.array([1.0]), np.array([1.0, 1.5]), np.ones((2, 1)), SweepSpec(), status=status)
    fig, ax = plt.subplots()
    try:
        ax.pcolormesh(sweep.f_hz, sweep.wavelength_L, sweep.speed, shading="auto")
        _marks(ax, sweep)
        lo, hi = ax.get_xlim()
        assert lo <= 0.5 and hi >= 1.5
    finally:
        plt.close(fig)
