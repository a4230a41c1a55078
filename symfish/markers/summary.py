"""What a recording says about the swim: tail-beat frequency, amplitude, speed, Strouhal number.

Definitions (one protocol for measured and simulated heads, so they compare
like with like):

* **head track**: the midpoint of the two head markers and the head axis
  (unit vector from the rear head marker to the front one), yaw = its angle;
* **cruising speed** ``U``: the midpoint's displacement along the head axis,
  accumulated frame by frame (``Σ Δp · ē``, ``ē`` the mean axis of the two
  frames), fitted by a straight line over the whole recording (m/s);
* **tail-beat frequency** ``f``: the peak of the Hann-windowed, zero-padded
  FFT of the tail marker's lateral motion (perpendicular to the mean head
  axis, relative to the head midpoint, linear trend removed), refined by a
  parabola through the peak bin (Hz);
* **tail amplitude** ``A``: the amplitude of the least-squares sinusoid at
  ``f`` in that lateral motion (m, half the peak-to-peak excursion);
* **Strouhal number** ``St = f · 2A / U`` (peak-to-peak excursion);
* **stride length** ``U / f`` (m per beat);
* **heading drift**: the slope of a straight-line fit of the unwrapped yaw
  times the duration (deg over the recording).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from symfish.infra.errors import BadValue, MarkerError
from symfish.markers.read import Recording

__all__ = [
    "HeadTrack",
    "MarkerSummary",
    "head_track",
    "track_from_markers",
    "track_speed",
    "dominant_frequency",
    "summarise",
]


@dataclass(frozen=True)
class HeadTrack:
    """Head-marker midpoint ``xy`` (N×2, m), unit head axis ``axis`` (N×2), unwrapped ``yaw`` (rad)."""

    t: np.ndarray
    xy: np.ndarray
    axis: np.ndarray
    yaw: np.ndarray


@dataclass(frozen=True)
class MarkerSummary:
    """The measured figures of one recording (module docstring for definitions)."""

    file: str
    n_frames: int
    duration_s: float
    tail_beat_hz: float
    tail_amplitude_m: float
    speed_m_s: float
    stride_m: float
    strouhal: float
    heading_drift_deg: float
    metres_per_unit: float
    repairs: dict

    def as_dict(self) -> dict:
        """A JSON-ready dict."""
        return asdict(self)


def head_track(rec: Recording) -> HeadTrack:
    """The head track of a recording (midpoint, axis, yaw)."""
    front, rear = rec.xy[:, rec.head[0]], rec.xy[:, rec.head[1]]
    return track_from_markers(rec.t, front, rear, rec.file)


def track_from_markers(t: np.ndarray, front: np.ndarray, rear: np.ndarray, file: str = "") -> HeadTrack:
    """A head track from the front and rear head-marker paths (N×2 each, m)."""
    d = front - rear
    norm = np.linalg.norm(d, axis=1)
    if not np.all(norm > 0):
        i = int(np.argmin(norm))
        raise MarkerError(
            f"{file}: head markers coincide", [BadValue(f"row {i + 1}", 0.0, "distinct head markers", file)]
        )
    axis = d / norm[:, None]
    yaw = np.unwrap(np.arctan2(axis[:, 1], axis[:, 0]))
    return HeadTrack(np.asarray(t, dtype=float), (front + rear) / 2, axis, yaw)


def track_speed(track: HeadTrack) -> float:
    """Cruising speed (m/s): slope of the along-axis displacement of the midpoint."""
    step = np.diff(track.xy, axis=0)
    mean_axis = track.axis[1:] + track.axis[:-1]
    mean_axis /= np.linalg.norm(mean_axis, axis=1)[:, None]
    s = np.concatenate([[0.0], np.cumsum(np.einsum("ij,ij->i", step, mean_axis))])
    return float(np.polyfit(track.t, s, 1)[0])


def dominant_frequency(signal: np.ndarray, fps: float, pad: int = 16) -> float:
    """Peak frequency (Hz) of a detrended signal.

    Hann window, zero padding to ``pad`` times the length, parabolic refinement.
    """
    x = np.asarray(signal, dtype=float)
    t = np.arange(x.size)
    x = x - np.polyval(np.polyfit(t, x, 1), t)
    n = int(2 ** math.ceil(math.log2(pad * x.size)))
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size), n=n))
    k = int(np.argmax(spec[1:-1])) + 1
    a, b, c = np.log(spec[k - 1 : k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) < 0 else 0.0
    return float((k + shift) * fps / n)


def _lateral(rec: Recording, track: HeadTrack, marker: int) -> np.ndarray:
    e = track.axis.mean(axis=0)
    e /= np.linalg.norm(e)
    normal = np.array([-e[1], e[0]])
    lat = (rec.xy[:, marker] - track.xy) @ normal
    return lat - np.polyval(np.polyfit(rec.t, lat, 1), rec.t)


def _sine_amplitude(t: np.ndarray, x: np.ndarray, f: float) -> float:
    w = 2 * math.pi * f
    basis = np.stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), t], axis=1)
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    return float(math.hypot(c[0], c[1]))


def summarise(rec: Recording, tail_marker: int | None = None, min_beats: float = 1.5) -> MarkerSummary:
    """Measured figures of a recording; ``tail_marker`` defaults to the last marker.

    MarkerError when the recording holds fewer than ``min_beats`` tail beats or
    the fish does not move forward.
    """
    k = rec.n_markers - 1 if tail_marker is None else int(tail_marker)
    if not 0 <= k < rec.n_markers or k in rec.head:
        raise MarkerError(
            f"{rec.file}: invalid tail marker",
            [BadValue("tail_marker", tail_marker, f"a non-head marker index < {rec.n_markers}", rec.file)],
        )
    track = head_track(rec)
    lat = _lateral(rec, track, k)
    f = dominant_frequency(lat, rec.fps)
    if f * rec.duration_s < min_beats:
        raise MarkerError(
            f"{rec.file}: too short to measure a tail beat",
            [BadValue("duration_s", rec.duration_s, f"at least {min_beats} beats of the {f:.3g} Hz peak", rec.file)],
        )
    amp = _sine_amplitude(rec.t, lat, f)
    speed = track_speed(track)
    if not speed > 0:
        raise MarkerError(
            f"{rec.file}: the fish does not swim forward",
            [BadValue("speed_m_s", speed, "> 0 (head marker 0 must be the front one)", rec.file)],
        )
    drift = float(np.polyfit(rec.t, track.yaw, 1)[0] * rec.duration_s)
    return MarkerSummary(
        rec.file,
        rec.n_frames,
        rec.duration_s,
        f,
        amp,
        speed,
        speed / f,
        f * 2 * amp / speed,
        math.degrees(drift),
        rec.metres_per_unit,
        dict(rec.repairs),
    )
