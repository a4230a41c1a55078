"""Read a tracker CSV of marker positions into metres, checking every cell.

File format: one row per video frame, ``x0, y0, x1, y1, …`` (pixels or
metres), comma-separated, no header. The scale comes from two markers a known
distance apart (``--scale 0,1=0.142``): metres per pixel = distance / the
median distance of those markers over the recording, so each video gets its
own scale. Image axes are taken as the world's (x, y): with image y pointing
down the world is mirrored, which flips the sign of yaw and lateral motion
but no speed, frequency or amplitude.

What is rejected (:class:`~symfish.infra.errors.MarkerError`, naming file, row and
column, 1-based as an editor shows them) and what may be repaired
(``repair=True``; the counts are in :attr:`Recording.repairs`):

* not UTF-8 text, an empty file, a blank line inside the data, a ragged row
  (column count differs from the first row's), an odd or too small column
  count, a header (a non-numeric first row), a non-numeric cell: always errors;
* fewer than ``min_frames`` frames: an error;
* an empty or NaN/inf cell (a marker the tracker lost): an error, or with
  ``repair`` the marker's position is linearly interpolated in time from its
  neighbouring good frames (``repairs["missing"]`` frames);
* a marker that jumps (moves faster than ``max_speed_m_s`` from its last good
  position — tracker loss or a swap): an error, or with ``repair`` the frames
  until it comes back are interpolated the same way (``repairs["jumps"]``);
* a gap longer than ``max_gap_frames``, or a marker lost at more than half
  of the frames: an error even with ``repair``;
* a frame identical to the one before (a repeated video frame): an error, or
  with ``repair`` interpolated like a lost marker (``repairs["duplicates"]``
  frames); more than 10 % of the frames repeated (a resampled video, e.g.
  every frame doubled) is an error even with ``repair``.

A wrong frame rate cannot be seen in a recording: it rescales time alone, so
speeds and frequencies scale with it while stride and Strouhal number stay
the same. The caller's ``fps`` is used as given (and printed by the CLI).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from symfish.infra.errors import BadValue, MarkerError
from symfish.infra.guard import read_input
from symfish.model.bounds import Bound

__all__ = [
    "MarkerScale",
    "Recording",
    "parse_scale",
    "parse_pair",
    "read_markers",
    "MAX_DUPLICATE_FRACTION",
    "MARKER_COORDINATE",
]

#: A marker coordinate as the tracker writes it (pixels, or metres)
MARKER_COORDINATE = Bound(
    -1.0e6, 1.0e6, "px or m", "a camera image is at most a few 10 000 pixels across, a tank far less in metres"
)
#: Most repeated frames (rows equal to the row before) ``repair`` interpolates, as a fraction of the frames
MAX_DUPLICATE_FRACTION = 0.1


@dataclass(frozen=True)
class MarkerScale:
    """Markers ``a`` and ``b`` are ``distance_m`` apart on the hardware."""

    a: int
    b: int
    distance_m: float


@dataclass(frozen=True)
class Recording:
    """A checked recording: ``xy`` (frames × markers × 2) in metres, at ``fps`` frames/s.

    ``head`` = (front marker, rear marker) of the rigid head, the front one at
    the nose; ``metres_per_unit`` the scale applied (1 for files in metres);
    ``repairs`` counts repaired marker-frames by kind.
    """

    file: str
    fps: float
    xy: np.ndarray
    head: tuple[int, int]
    metres_per_unit: float
    sha256: str
    repairs: dict[str, int] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """Number of frames N."""
        return int(self.xy.shape[0])

    @property
    def n_markers(self) -> int:
        """Number of markers M."""
        return int(self.xy.shape[1])

    @property
    def t(self) -> np.ndarray:
        """Frame times (s) from 0."""
        return np.arange(self.n_frames) / self.fps

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame (s)."""
        return (self.n_frames - 1) / self.fps


def parse_pair(text: str, what: str = "head") -> tuple[int, int]:
    """``"0,1"`` → (0, 1); MarkerError naming ``what`` otherwise."""
    try:
        a, b = (int(v) for v in str(text).split(","))
    except ValueError:
        raise MarkerError(f"invalid {what} markers", [BadValue(what, text, "two marker indices 'I,J'")]) from None
    if a < 0 or b < 0 or a == b:
        raise MarkerError(f"invalid {what} markers", [BadValue(what, text, "two different indices ≥ 0")])
    return a, b


def parse_scale(text: str) -> MarkerScale:
    """``"0,1=0.142"`` → MarkerScale(0, 1, 0.142) (metres)."""
    pair, _, dist = str(text).partition("=")
    a, b = parse_pair(pair, "scale")
    try:
        d = float(dist)
    except ValueError:
        d = math.nan
    if not (math.isfinite(d) and 0 < d < 100):
        raise MarkerError("invalid scale", [BadValue("scale", text, "'I,J=DISTANCE_M' with 0 < distance < 100 m")])
    return MarkerScale(a, b, d)


def _fail(file: str, message: str, row: int | None, col: int | None, value: object, allowed: str) -> MarkerError:
    where = []
    if row is not None:
        where.append(f"row {row}")
    if col is not None:
        where.append(f"column {col} ({'xy'[(col - 1) % 2]}{(col - 1) // 2})")
    return MarkerError(f"{file}: {message}", [BadValue(", ".join(where) or "file", value, allowed, file)])


def _cells(file: str, raw: bytes) -> tuple[np.ndarray, list[tuple[int, int, str]]]:
    """Parse the text into a float array; return it and the (row, col, text) of missing cells (0-based)."""
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _fail(file, "not a UTF-8 text file", None, None, f"byte {exc.start}", "a CSV text file") from None
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise _fail(file, "empty file", None, None, "", "one row per frame: x0,y0,x1,y1,…")
    width = len(lines[0].split(","))
    if width < 4 or width % 2:
        raise _fail(file, "wrong number of columns", 1, None, width, "an even number ≥ 4 (x,y per marker)")
    data = np.empty((len(lines), width))
    missing = []
    for r, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != width:
            raise _fail(file, "ragged row", r + 1, None, f"{len(cells)} columns", f"{width} columns like row 1")
        for c, cell in enumerate(cells):
            s = cell.strip()
            try:
                v = float(s) if s else math.nan
            except ValueError:
                msg = "a header row (not supported: remove it)" if r == 0 else "a cell is not a number"
                raise _fail(file, msg, r + 1, c + 1, s[:40], "a number (empty/NaN = lost marker)") from None
            if not math.isfinite(v):
                missing.append((r, c, s[:40] or "(empty)"))
                v = math.nan
            elif not MARKER_COORDINATE.holds(v):
                raise _fail(file, "a cell is out of range", r + 1, c + 1, s[:40], MARKER_COORDINATE.text())
            data[r, c] = v
    return data, missing


def _duplicates(file: str, data: np.ndarray, repair: bool) -> int:
    """Rows identical to the row before (a repeated video frame): an error, or with ``repair``
    blanked in place (interpolated like lost markers); their count. More than
    :data:`MAX_DUPLICATE_FRACTION` of the frames repeated is an error even with ``repair``."""
    same = np.flatnonzero(np.all(data[1:] == data[:-1], axis=1)) + 1
    if not same.size:
        return 0
    n = data.shape[0]
    if not repair or same.size > MAX_DUPLICATE_FRACTION * n:
        why = (
            "a resampled video or a tracker that repeats frames: the frame rate of the file is not the "
            "camera's; remove the repeats"
            if same.size > MAX_DUPLICATE_FRACTION * n
            else "distinct rows, or repair=True (--repair) to interpolate repeated frames"
        )
        raise _fail(
            file,
            f"{same.size} of {n} frames repeat the row before",
            int(same[0]) + 1,
            None,
            f"{same.size} repeated frames",
            why,
        )
    data[same] = math.nan
    return int(same.size)


def _scale(file: str, xy: np.ndarray, scale: MarkerScale | None) -> float:
    if scale is None:
        return 1.0
    m = xy.shape[1]
    for i in (scale.a, scale.b):
        if i >= m:
            raise _fail(file, "scale marker out of range", None, None, i, f"a marker index < {m}")
    d = np.linalg.norm(xy[:, scale.a] - xy[:, scale.b], axis=1)
    d = d[np.isfinite(d)]
    med = float(np.median(d)) if d.size else math.nan
    if not (math.isfinite(med) and med > 0):
        raise _fail(file, f"markers {scale.a} and {scale.b} never apart", None, None, med, "a positive distance")
    return scale.distance_m / med


def _lost_frames(xy: np.ndarray, k: int, step_m: float) -> np.ndarray:
    """Frames where marker k is missing or away from its last good position by more than allowed."""
    p = xy[:, k]
    lost = ~np.isfinite(p).all(axis=1)
    last, since = None, 0
    for i in range(len(p)):
        since += 1
        if lost[i]:
            continue
        if last is not None and np.linalg.norm(p[i] - p[last]) > step_m * since:
            lost[i] = True
            continue
        last, since = i, 0
    return lost


def _repair(
    file: str, xy: np.ndarray, step_m: float, max_gap: int, repair: bool, missing: list[tuple[int, int, str]]
) -> dict[str, int]:
    """Interpolate lost marker-frames in place (or raise); return the counts."""
    if missing and not repair:
        r, c, text = missing[0]
        raise _fail(
            file,
            f"empty or NaN/inf cell ({len(missing)} in all)",
            r + 1,
            c + 1,
            text,
            "a number, or repair=True (--repair) to interpolate lost markers",
        )
    counts = {"missing": len({(r, c // 2) for r, c, _ in missing}), "jumps": 0}
    n = xy.shape[0]
    for k in range(xy.shape[1]):
        absent = ~np.isfinite(xy[:, k]).all(axis=1)
        lost = _lost_frames(xy, k, step_m)
        jumped = lost & ~absent
        if jumped.any() and not repair:
            r = int(np.argmax(jumped))
            raise _fail(
                file,
                f"marker {k} jumps (tracker loss?)",
                r + 1,
                2 * k + 1,
                f"{np.linalg.norm(np.diff(xy[r - 1 : r + 1, k], axis=0)):.4g} m in one frame",
                f"at most {step_m:.4g} m per frame, or repair=True (--repair)",
            )
        if not lost.any():
            continue
        if lost.sum() > n // 2:
            raise _fail(
                file,
                f"marker {k} is lost in {lost.sum()} of {n} frames",
                None,
                2 * k + 1,
                int(lost.sum()),
                "tracked in most frames",
            )
        edges = np.diff(np.concatenate([[0], lost.astype(int), [0]]))
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
            if b - a > max_gap:
                raise _fail(
                    file,
                    f"marker {k} lost for {b - a} frames",
                    int(a) + 1,
                    2 * k + 1,
                    int(b - a),
                    f"gaps of at most {max_gap} frames",
                )
        good = np.flatnonzero(~lost)
        for d in range(2):
            xy[lost, k, d] = np.interp(np.flatnonzero(lost), good, xy[good, k, d])
        counts["jumps"] += int(jumped.sum())
    return counts


def read_markers(
    path: str | Path,
    fps: float,
    scale: MarkerScale | None = None,
    head: tuple[int, int] = (0, 1),
    *,
    repair: bool = False,
    min_frames: int = 60,
    max_speed_m_s: float = 3.0,
    max_gap_frames: int = 6,
) -> Recording:
    """Read and check one recording (module docstring); positions in metres.

    ``fps`` frames per second; ``scale`` None when the file is in metres;
    ``max_speed_m_s`` the fastest a marker may move between frames before it
    counts as a jump (3 m/s: 50 mm per frame at 60 fps).
    """
    file = str(path)
    if not (math.isfinite(fps) and 1 <= fps <= 100000):
        raise MarkerError("invalid frame rate", [BadValue("fps", fps, "1 to 100000 frames per second", file)])
    raw = read_input(path, "marker", MarkerError)  # at most LIMITS_MB["marker"] MB
    data, missing = _cells(file, raw)
    duplicates = _duplicates(file, data, repair)
    if data.shape[0] < min_frames:
        raise _fail(file, "too few frames", None, None, data.shape[0], f"at least {min_frames} frames")
    xy = data.reshape(data.shape[0], -1, 2)
    for i in head:
        if i >= xy.shape[1]:
            raise _fail(file, "head marker out of range", None, None, i, f"a marker index < {xy.shape[1]}")
    mpu = _scale(file, xy, scale)
    xy = xy * mpu
    repairs = _repair(file, xy, max_speed_m_s / fps, max_gap_frames, repair, missing) | {"duplicates": duplicates}
    return Recording(file, float(fps), xy, (int(head[0]), int(head[1])), mpu, hashlib.sha256(raw).hexdigest(), repairs)
