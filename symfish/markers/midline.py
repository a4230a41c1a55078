"""Body motion relative to the head → a smooth midline per frame → the model's joint angles.

Head frame of a recording: origin at the front head marker (taken to be at
the nose), x from the nose towards the tail along the head axis, y lateral —
the wave frame of :mod:`symfish.gait.chain`, so the gait stage's chain fit
applies unchanged. Tail markers are those whose mean x lies behind joint 1
(the model's head length); markers on the rigid part are not used.

Per frame (README of the fishsim data: raw angles between neighbouring tail
markers are unusable):

1. each tail marker's time-mean lateral offset is removed (the markers sit
   off the midline; ASSUMED: the mean joint angles are zero, a symmetric gait);
2. a cubic ``y = c1 ξ + c2 ξ² + c3 ξ³``, ``ξ = x − ℓ_head``, is fitted by least
   squares: it passes through joint 1 on the rigid body's axis (``y = 0``)
   with a free slope;
3. :func:`symfish.gait.fit.fit_closed_form` puts the model's chain on that
   midline (each joint on the curve at its segment length) → joint angles;
4. when the last tail marker lies on the last link (behind the last joint:
   the fin-tip marker), the chain's tip follows it: the tail markers'
   along-body distances behind joint 1 are first scaled so the fin marker's
   (95th percentile over the frames of its distance from joint 1, the
   nearly straight tail) is the model's tail length (:func:`fit_tail_length`),
   and after step 3 the last joint's angle is set so the chain's tip has
   the fin marker's lateral position (:func:`tip_on_marker`). Lateral
   positions are never scaled. Measured on the bundled recordings: their
   fin marker is 0.220–0.226 m behind joint 1 where the model's tail is
   0.189 m (0.188 m in f0_50; the video scales come from the head markers
   and differ by a few %), and the cubic smooths the rigid fin's swing
   away: the tip's swing was 82–89 % of the fin marker's (fundamental; 104 %
   at 0.38 Hz) and lagged by up to 8°; now it is within 0.6 % and 0.3°, the
   body residual as before (1.7–3.7 mm per frame).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace

import numpy as np

from symfish.gait.chain import PlanarChain, planar_chain
from symfish.gait.fit import fit_closed_form
from symfish.infra.errors import BadValue, MarkerError
from symfish.markers.read import Recording
from symfish.markers.summary import head_track
from symfish.model.fish import FishModel

__all__ = [
    "BodyFrames",
    "CubicMidline",
    "body_frames",
    "chain_polyline",
    "frame_angles",
    "polyline_distance",
    "fit_tail_length",
    "tip_on_marker",
]


@dataclass(frozen=True)
class BodyFrames:
    """Tail markers in the head frame: ``x``, ``y`` (N×K, m; mean lateral offsets removed)."""

    t: np.ndarray
    markers: tuple[int, ...]
    x: np.ndarray
    y: np.ndarray
    offsets_m: np.ndarray


class CubicMidline:
    """Per-frame cubic midlines ``y = c1 ξ + c2 ξ² + c3 ξ³``, linear in t between frames.

    Duck-types the parts of :class:`symfish.waves.Wave` the chain fit uses
    (``h``, ``derivatives``).
    """

    def __init__(self, t: np.ndarray, coeffs: np.ndarray, x0: float) -> None:
        self.t, self.c, self.x0 = np.asarray(t), np.asarray(coeffs), float(x0)

    def _coeffs(self, t: np.ndarray) -> list[np.ndarray]:
        return [np.interp(t, self.t, self.c[:, k]) for k in range(3)]

    def derivatives(self, x: np.ndarray, t: np.ndarray) -> SimpleNamespace:
        """h (m), h_x (1), h_xx (1/m) at (x, t)."""
        x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
        c1, c2, c3 = self._coeffs(t)
        s = x - self.x0
        return SimpleNamespace(
            h=((c3 * s + c2) * s + c1) * s, h_x=(3 * c3 * s + 2 * c2) * s + c1, h_xx=6 * c3 * s + 2 * c2
        )

    def h(self, x: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Lateral position (m) of the midline at x (m behind the nose), time t (s)."""
        return self.derivatives(x, t).h


def body_frames(rec: Recording, chain: PlanarChain) -> BodyFrames:
    """The recording's tail markers in the head frame (module docstring)."""
    track = head_track(rec)
    e = track.axis
    n = np.stack([-e[:, 1], e[:, 0]], axis=1)
    rel = rec.xy - rec.xy[:, rec.head[0]][:, None, :]
    x = -np.einsum("nkd,nd->nk", rel, e)
    y = -np.einsum("nkd,nd->nk", rel, n)
    tail = tuple(k for k in range(rec.n_markers) if k not in rec.head and x[:, k].mean() >= chain.head_length_m)
    if len(tail) < 3:
        raise MarkerError(
            f"{rec.file}: too few tail markers for a midline",
            [
                BadValue(
                    "markers",
                    len(tail),
                    f"at least 3 markers behind joint 1 ({chain.head_length_m:.3g} m behind the nose)",
                    rec.file,
                )
            ],
        )
    offsets = y[:, tail].mean(axis=0)
    return BodyFrames(rec.t, tail, x[:, tail], y[:, tail] - offsets, offsets)


def _cubic_fit(frames: BodyFrames, x0: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame cubic coefficients (N×3) and RMS residual (N, m)."""
    s = frames.x - x0
    A = np.stack([s, s**2, s**3], axis=2)  # N×K×3
    AtA = np.einsum("nki,nkj->nij", A, A)
    Atb = np.einsum("nki,nk->ni", A, frames.y)
    c = np.linalg.solve(AtA, Atb[..., None])[..., 0]
    resid = frames.y - np.einsum("nki,ni->nk", A, c)
    return c, np.sqrt((resid**2).mean(axis=1))


def chain_polyline(chain: PlanarChain, q: np.ndarray) -> np.ndarray:
    """Head-frame vertices (N×(n+2)×2, m) of the chain with angles q (N×n): nose, joint 1, …, tail tip."""
    q = np.atleast_2d(q)
    phi = np.cumsum(q + np.asarray(chain.theta_offset_rad), axis=1)
    lengths = np.asarray(chain.lengths_m)
    zero = np.zeros((len(q), 1))
    px = chain.head_length_m + np.concatenate([zero, np.cumsum(lengths * np.cos(phi), axis=1)], axis=1)
    py = np.concatenate([zero, np.cumsum(lengths * np.sin(phi), axis=1)], axis=1)
    nose = np.zeros((len(q), 1, 2))
    return np.concatenate([nose, np.stack([px, py], axis=2)], axis=1)


def polyline_distance(vertices: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance (N×K, m) of points (x, y) (N×K) to the per-frame polylines (N×V×2).

    The last segment is extended by its own length: a marker past the tail
    tip (the fin marker, tracked a little behind the model's tip) is measured
    against the last link's line, on which it sits rigidly.
    """
    a, b = vertices[:, None, :-1, :], vertices[:, None, 1:, :]  # N×1×S×2
    p = np.stack([x, y], axis=2)[:, :, None, :]  # N×K×1×2
    ab = b - a
    hi = np.ones(ab.shape[2])
    hi[-1] = 2.0
    u = np.clip(np.sum((p - a) * ab, axis=3) / np.maximum(np.sum(ab * ab, axis=3), 1e-30), 0.0, hi)
    d = np.linalg.norm(a + u[..., None] * ab - p, axis=3)
    return d.min(axis=2)


def frame_angles(rec: Recording, model: FishModel) -> tuple[np.ndarray, BodyFrames, np.ndarray]:
    """Joint angles (N×n, rad) per frame, the body frames, and the cubic-fit residual (N, m)."""
    chain = planar_chain(model)
    frames = body_frames(rec, chain)
    last_joint = chain.head_length_m + float(np.sum(chain.lengths_m[:-1]))
    fin = frames.x[:, -1].mean() > last_joint  # the last tail marker is on the last link: the fin tip
    if fin:
        frames = fit_tail_length(frames, chain)
    c, resid = _cubic_fit(frames, chain.head_length_m)
    q = fit_closed_form(chain, CubicMidline(frames.t, c, chain.head_length_m), frames.t)  # type: ignore[arg-type]
    if fin:
        q = tip_on_marker(chain, q, frames.y[:, -1], rec.file)
    return q, frames, resid


def fit_tail_length(frames: BodyFrames, chain: PlanarChain) -> BodyFrames:
    """``frames`` with the along-body distances behind joint 1 scaled so the last marker's 95th-percentile
    distance from joint 1 is the chain's tail length (module docstring, step 4); lateral ones unchanged."""
    x1 = chain.head_length_m
    reach = float(np.percentile(np.hypot(frames.x[:, -1] - x1, frames.y[:, -1]), 95))
    return replace(frames, x=x1 + (frames.x - x1) * (float(np.sum(chain.lengths_m)) / reach))


def tip_on_marker(chain: PlanarChain, q: np.ndarray, y_tip: np.ndarray, file: str = "") -> np.ndarray:
    """``q`` (N×n, rad) with the last joint's angle set so the chain's tip is at lateral ``y_tip`` (N, m).

    The last link keeps its length; it turns about the last joint, whose
    position the other angles fix. MarkerError when the marker is farther
    sideways from the last joint than the link is long.
    """
    V = chain_polyline(chain, q)
    before = np.cumsum(q + np.asarray(chain.theta_offset_rad), axis=1)[:, -2]
    reach = (np.asarray(y_tip, dtype=float) - V[:, -2, 1]) / chain.lengths_m[-1]
    if not np.all(np.abs(reach) < 1.0):
        i = int(np.argmax(np.abs(reach)))
        raise MarkerError(
            f"{file}: the fin marker is out of the last link's reach",
            [
                BadValue(
                    f"frame {i + 1}",
                    f"{abs(reach[i]) * chain.lengths_m[-1]:.4g} m sideways",
                    f"< the last link's {chain.lengths_m[-1]:.4g} m",
                    file,
                )
            ],
        )
    out = np.array(q, dtype=float, copy=True)
    out[:, -1] = np.arcsin(reach) - before - chain.theta_offset_rad[-1]
    return out
