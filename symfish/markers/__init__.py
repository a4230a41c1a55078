"""Tracked-marker recordings of a real fish: reading, measured figures, measured-kinematics gait.

::

    from symfish.markers import read_markers, parse_scale, summarise
    rec = read_markers("markers_f1_00.csv", fps=60, scale=parse_scale("0,1=0.142"), head=(0, 1))
    print(summarise(rec))       # tail-beat frequency, amplitude, speed, Strouhal, drift
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "HeadTrack",
    "MarkerScale",
    "MarkerSummary",
    "Recording",
    "dominant_frequency",
    "head_track",
    "parse_pair",
    "parse_scale",
    "read_markers",
    "summarise",
    "track_from_markers",
    "track_speed",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.markers.read": ("MarkerScale", "Recording", "parse_pair", "parse_scale", "read_markers"),
        "symfish.markers.summary": (
            "HeadTrack",
            "MarkerSummary",
            "dominant_frequency",
            "head_track",
            "summarise",
            "track_from_markers",
            "track_speed",
        ),
    },
)
