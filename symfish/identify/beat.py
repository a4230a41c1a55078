"""Within-beat figures of a replay against its recording: the tail tip, the head's yaw and surge.

Each figure is the least-squares sinusoid (with a constant and a linear
trend) at a harmonic of the recording's tail-beat frequency f:

* **tail tip** (at f): the fin marker's lateral position in the head frame
  (:func:`symfish.markers.midline.body_frames`, mean offset removed) against
  the replayed chain's tip (the gait's Fourier series through
  :func:`~symfish.markers.midline.chain_polyline`): amplitudes (m), their
  ratio, and the tip's phase minus the marker's (deg, positive = the tip leads);
* **yaw recoil** (at f): amplitude of the head's yaw (deg), measured and simulated;
* **surge** (at 2f, the thrust's own frequency): amplitude of the head's
  along-axis velocity (m/s), from the along-axis distance of
  :func:`symfish.identify.track.measured_along`, measured and simulated.
"""

from __future__ import annotations

import math

import numpy as np

from symfish.gait.chain import planar_chain
from symfish.identify.cases import Replay, ReplayCase
from symfish.identify.track import measured_along, simulated_track
from symfish.markers.midline import body_frames, chain_polyline

__all__ = ["harmonic", "beat_figures"]


def harmonic(t: np.ndarray, x: np.ndarray, f: float) -> tuple[float, float]:
    """Amplitude and phase (rad) of ``a cos(2πft) + b sin(2πft)`` fitted with a line to x(t)."""
    w = 2 * math.pi * f * np.asarray(t, dtype=float)
    B = np.stack([np.cos(w), np.sin(w), np.ones_like(w), np.asarray(t, dtype=float)], axis=1)
    a, b = np.linalg.lstsq(B, np.asarray(x, dtype=float), rcond=None)[0][:2]
    return float(math.hypot(a, b)), float(math.atan2(b, a))


def _wrap_deg(rad: float) -> float:
    return math.degrees((rad + math.pi) % (2 * math.pi) - math.pi)


def beat_figures(replay: Replay, case: ReplayCase, poses: np.ndarray) -> dict[str, float]:
    """The module docstring's figures for one replayed recording (``poses``: N×3 base poses)."""
    t, f = case.recording.t, case.gait.f_hz
    chain = planar_chain(replay.model)
    fin, fin_phase = harmonic(t, body_frames(case.recording, chain).y[:, -1], f)
    tip, tip_phase = harmonic(t, chain_polyline(chain, case.gait.angles(t))[:, -1, 1], f)
    sim = simulated_track(replay, case, poses)
    yaw_m, yaw_s = (harmonic(t, tr.yaw, f)[0] for tr in (case.track, sim))
    surge_m, surge_s = (2 * math.pi * 2 * f * harmonic(t, measured_along(tr), 2 * f)[0] for tr in (case.track, sim))
    return {
        "fin_marker_amplitude_m": fin,
        "chain_tip_amplitude_m": tip,
        "tip_amplitude_ratio": tip / fin,
        "tip_phase_deg": _wrap_deg(tip_phase - fin_phase),
        "yaw_amplitude_measured_deg": math.degrees(yaw_m),
        "yaw_amplitude_simulated_deg": math.degrees(yaw_s),
        "surge_amplitude_measured_m_s": surge_m,
        "surge_amplitude_simulated_m_s": surge_s,
    }
