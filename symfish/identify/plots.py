"""Figures of an identification and a prediction: simulated vs measured head, lateral motion, speeds."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from symfish.gait.chain import planar_chain
from symfish.identify.cases import Replay, ReplayCase
from symfish.identify.results import Prediction
from symfish.identify.track import measured_along, simulated_track
from symfish.infra.plots import plt, save
from symfish.markers.midline import chain_polyline
from symfish.markers.summary import HeadTrack
from symfish.model.fish import FishModel

__all__ = ["FitPage", "begin_fit", "plot_fit", "plot_speeds", "head_paths", "heading_drift_deg", "HEADING_NOTE"]

#: Why the simulated head does not follow the measured one's turn (the x–y panel's legend title).
HEADING_NOTE = (
    "same start pose; the replayed gait is symmetric,\nso it cannot turn: the fit compares "
    "distance\nalong the head axis and detrended yaw, not the turn"
)


def _name(case: ReplayCase) -> str:
    return Path(case.recording.file).stem


def heading_drift_deg(track: HeadTrack) -> float:
    """The head's turn over a track (deg): the straight-line fit of its yaw times its duration,
    as :func:`symfish.markers.summarise` reports it."""
    return math.degrees(float(np.polyfit(track.t, track.yaw, 1)[0] * (track.t[-1] - track.t[0])))


def head_paths(ax, measured: HeadTrack, simulated: HeadTrack) -> None:
    """The measured and simulated head paths in x–y (m), one metre as long on both axes.

    The two headings part because the recorded fish turns (its heading drift,
    in the legend) and the replay cannot: its gait is the recording's made
    symmetric, so it holds its start heading, and the fit compares the distance
    along the head axis and the detrended yaw, leaving the turn out
    (:mod:`symfish.identify.track`). The legend's title says so.
    """
    _measured_path(ax, measured)
    _simulated_path(ax, simulated)


def _measured_path(ax, measured: HeadTrack) -> None:
    ax.plot(*measured.xy.T, "k-", lw=1, label=f"measured head (turns {heading_drift_deg(measured):+.1f}°)")


def _simulated_path(ax, simulated: HeadTrack) -> None:
    ax.plot(*simulated.xy.T, "C1--", lw=1, label=f"simulated head (turns {heading_drift_deg(simulated):+.1f}°)")
    ax.set(xlabel="x (m)", ylabel="y (m)")
    ax.set_aspect("equal", adjustable="datalim")  # 1:1, the panel keeps its size
    ax.legend(fontsize=7, title=HEADING_NOTE, title_fontsize=6)


@dataclass
class FitPage:
    """:func:`plot_fit`'s page in two steps: :func:`begin_fit` draws what the recordings alone give
    (before the fit: the measured head, the fin marker and the replayed gait's tail tip, the page's
    layout), :meth:`finish` adds the simulated head and the within-beat titles and saves. Each
    panel gets its lines in the order they always came (measured, then simulated) and a draw
    makes nothing of the split: the PNG is byte for byte the one drawn in one go."""

    fig: Any
    axes: np.ndarray
    cases: Sequence[ReplayCase]

    def finish(
        self, replay: Replay, poses: Sequence[np.ndarray], path: str | Path, beats: Sequence[dict] | None = None
    ) -> Path:
        """Add each recording's simulated head (``poses``) and ``beats``' titles; save the PNG at ``path``."""
        for j, (case, P) in enumerate(zip(self.cases, poses, strict=True)):
            sim = simulated_track(replay, case, P)
            ax = self.axes[0, j]
            ax.plot(case.recording.t, measured_along(sim), "C1--", label="simulated")
            ax.legend(fontsize=7)
            ax = self.axes[1, j]
            _simulated_path(ax, sim)
            if beats:
                b = beats[j]
                ax.set_title(
                    f"yaw {b['yaw_amplitude_measured_deg']:.1f}° / {b['yaw_amplitude_simulated_deg']:.1f}°, "
                    f"surge {1000 * b['surge_amplitude_measured_m_s']:.0f} / "
                    f"{1000 * b['surge_amplitude_simulated_m_s']:.0f} mm/s (meas. / sim.)",
                    fontsize=8,
                    y=TITLE_Y,
                )
            ax = self.axes[2, j]
            if beats:
                b = beats[j]
                ax.set_title(
                    f"tip amplitude {100 * b['tip_amplitude_ratio']:.1f} % of the fin marker's, "
                    f"phase {b['tip_phase_deg']:+.1f}°",
                    fontsize=8,
                    y=TITLE_Y,
                )
            ax.legend(fontsize=7)
        return save(self.fig, path, crop=False)

    def close(self) -> None:
        """Discard the page unsaved (its figure closed)."""
        plt.close(self.fig)


#: the panels' titles' height (axes fraction), set rather than placed by the draw: Matplotlib places a
#: title above whatever sits at the axes' top (top ticks, the y axis's offset text), measuring every
#: panel's y tick labels to find out; these panels have no top ticks and no offset text (:func:`begin_fit`
#: turns the y offset off; their values, metres, millimetres and seconds of a tank swim, never reach
#: the ×10ⁿ of scientific notation), so the place is always 1.0
TITLE_Y = 1.0

#: major ticks made per axis by :func:`begin_fit` (identify.png's axes draw 6-9; a draw makes more if
#: it needs them, and those it does not need are never drawn)
TICKS_AHEAD = 8


def begin_fit(model: FishModel, cases: Sequence[ReplayCase], title: str) -> FitPage:
    """The part of :func:`plot_fit`'s page the recordings alone give (:class:`FitPage`)."""
    chain = planar_chain(model)
    fig, axes = plt.subplots(3, len(cases), figsize=(4.2 * len(cases), 9), squeeze=False)
    for j, case in enumerate(cases):
        t = case.recording.t
        ax = axes[0, j]
        ax.plot(t, measured_along(case.track), "k-", label="measured")
        ax.set(xlabel="t (s)", ylabel="head distance along its axis (m)")
        ax.set_title(_name(case), y=TITLE_Y)
        _measured_path(axes[1, j], case.track)
        ax = axes[2, j]
        tip = chain_polyline(chain, case.gait.angles(t))[:, -1, 1]
        rec = case.recording
        e, n0 = case.track.axis, rec.xy[:, rec.head[0]]
        rel = rec.xy[:, -1] - n0
        lateral = -(rel[:, 0] * -e[:, 1] + rel[:, 1] * e[:, 0])
        ax.plot(t, 1000 * (lateral - lateral.mean()), "k.", ms=2, label="fin marker (head frame)")
        ax.plot(t, 1000 * tip, "C1-", lw=1, label="replayed chain tip")
        ax.set(xlabel="t (s)", ylabel="lateral (mm)")
    fig.suptitle(title)
    _fixed_layout(fig, len(cases))
    for ax in axes.flat:  # the tick artists drawing makes on demand, made now (draw uses the first it needs)
        ax.ticklabel_format(axis="y", useOffset=False)  # no offset text at the top for the title to clear (TITLE_Y)
        ax.xaxis.get_major_ticks(TICKS_AHEAD)
        ax.yaxis.get_major_ticks(TICKS_AHEAD)
    return FitPage(fig, axes, cases)


def plot_fit(
    replay: Replay,
    cases: Sequence[ReplayCase],
    poses: Sequence[np.ndarray],
    path: str | Path,
    title: str,
    beats: Sequence[dict] | None = None,
) -> Path:
    """Three rows per recording: head position vs time, trajectory overlay, lateral tail-tip motion.

    ``beats`` (:func:`symfish.identify.beat.beat_figures` per recording) titles the rows with the
    within-beat figures: yaw and surge amplitudes measured / simulated, the tip's amplitude and phase.
    The page is :func:`begin_fit` then :meth:`FitPage.finish` (``symfish identify`` draws the first
    part while the fit runs).
    """
    return begin_fit(replay.model, cases, title).finish(replay, poses, path, beats)


def _fixed_layout(fig, columns: int) -> None:
    """Margins and gaps in inches for :func:`plot_fit`'s 3-row page (room for the tick labels, axis
    labels and two-line titles), set directly: ``tight_layout`` measures every text first, a draw
    pass that was a third of the plot's time, and cropping after it another."""
    width, height = fig.get_size_inches()
    left, right, top, bottom, gap_x, gap_y = 0.75, 0.15, 0.7, 0.6, 0.85, 0.8
    axes_w = (width - left - right - (columns - 1) * gap_x) / columns
    axes_h = (height - top - bottom - 2 * gap_y) / 3
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        top=1 - top / height,
        bottom=bottom / height,
        wspace=gap_x / axes_w,
        hspace=gap_y / axes_h,
    )


def plot_speeds(
    predictions: Sequence[Prediction],
    path: str | Path,
    title: str,
    peer: Sequence[float] | None = None,
    fitted_on: Sequence[str] = (),
) -> Path:
    """Cruising speed vs tail-beat frequency: measured points, predictions with their 95 % bands as error
    bars where they have one (and the EBT peer); one point per recording, none joined by a line."""
    fig, ax = plt.subplots(figsize=(6, 4))
    f = np.array([p.tail_beat_hz for p in predictions])
    ax.plot(f, [p.measured_speed_m_s for p in predictions], "ko", label="measured")
    speed = np.array([p.predicted_speed_m_s for p in predictions])
    banded = [p.predicted_speed_low_m_s is not None for p in predictions]
    if any(banded):
        lo = np.array(
            [
                p.predicted_speed_low_m_s if b else p.predicted_speed_m_s
                for p, b in zip(predictions, banded, strict=True)
            ]
        )
        hi = np.array(
            [
                p.predicted_speed_high_m_s if b else p.predicted_speed_m_s
                for p, b in zip(predictions, banded, strict=True)
            ]
        )
        ax.errorbar(
            f,
            speed,
            yerr=[speed - lo, hi - speed],
            fmt="C1s",
            ls="none",
            capsize=3,
            label="symfish prediction (95 % band)",
        )
    else:
        ax.plot(f, speed, "C1s", ls="none", label="symfish prediction")
    if peer is not None:
        ax.plot(f, peer, "C2^", ls="none", label="EBT peer")
    for p in predictions:
        if Path(p.file).name in fitted_on:
            ax.annotate(
                "fit", (p.tail_beat_hz, p.measured_speed_m_s), textcoords="offset points", xytext=(4, -10), fontsize=7
            )
    ax.set(xlabel="tail-beat frequency (Hz)", ylabel="cruising speed (m/s)", title=title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save(fig, path)
