"""A recording checked against the marker layout its model declares (``[markers]``, :mod:`symfish.model.markers`).

Two things must fit: the number of markers, and where they sit. Each
marker's distance from marker 0 (median over the recording, m after the
scale) is compared with its position along the model's straight body; the
RMS of the differences over the markers must be within the layout's
``tolerance_m``. The RMS, not each marker alone, because a tracker may
collapse neighbouring tail markers onto one point for most of a recording
(the bundled 2.25 Hz one: marker 4 sits 0.10 m off in 90 % of its frames)
while a recording of another fish, in another marker order or at a wrong
scale is off everywhere. A bent body shortens the distances, markers off
the midline lengthen them: a few centimetres either way.
"""

from __future__ import annotations

import numpy as np

from symfish.infra.errors import BadValue, MarkerError
from symfish.markers.read import Recording
from symfish.model.fish import MarkerLayout

__all__ = ["marker_distances", "check_layout"]


def marker_distances(rec: Recording) -> np.ndarray:
    """Each marker's median distance from marker 0 over the recording (m), in column order."""
    return np.median(np.linalg.norm(rec.xy - rec.xy[:, :1], axis=2), axis=0)


def check_layout(rec: Recording, layout: MarkerLayout) -> float:
    """The RMS offset (m) of ``rec``'s markers from ``layout``; MarkerError when they do not fit."""
    where = "the model's [markers] table"
    if rec.n_markers != layout.count:
        raise MarkerError(
            f"{rec.file}: {rec.n_markers} markers, the model expects {layout.count}",
            [
                BadValue(
                    "markers",
                    f"{rec.n_markers} markers ({2 * rec.n_markers} columns)",
                    f"{layout.count} markers ({2 * layout.count} columns), as {where} lists",
                    rec.file,
                )
            ],
        )
    expected = np.asarray(layout.positions_m) - layout.positions_m[0]
    off = marker_distances(rec) - expected
    rms = float(np.sqrt(np.mean(off**2)))
    if rms > layout.tolerance_m:
        k = int(np.argmax(np.abs(off)))
        raise MarkerError(
            f"{rec.file}: the markers do not sit where the model puts them",
            [
                BadValue(
                    "marker spacing",
                    f"{1000 * rms:.1f} mm RMS off (marker {k}: {expected[k] + off[k]:.4g} m behind "
                    f"marker 0, expected {expected[k]:.4g} m)",
                    f"at most {1000 * layout.tolerance_m:.1f} mm RMS ({where}; another fish's recording, another "
                    "marker order or a wrong --scale?)",
                    rec.file,
                )
            ],
        )
    return rms
