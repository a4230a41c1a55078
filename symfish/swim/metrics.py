"""Swimming metrics (SPEC §6, §8): plain functions of sampled paths and kinematics.

Every path function takes any sequence of ``(x, y)`` points (m) — a simulated
trajectory or one digitised from a paper — and the path functions
(:func:`path_length`, :func:`straight_distance`, :func:`deviation_percent`,
:func:`mean_speed`) also ``(x, y, z)`` points of a 3-D swim:

* :func:`path_length` — eq 18, ``Σ √((x_{i+1} − x_i)² + (y_{i+1} − y_i)²)``,
  in 3-D with ``+ (z_{i+1} − z_i)²`` under the root;
* :func:`deviation_percent` — ``(path − straight)/straight · 100``;
* :func:`performance_index` — eq 17, ``(d_without − d_with)/d_total``; the
  paper leaves ``d_total`` vague: symfish uses the baseline's ``d_without``
  (so PI is the fractional saving of the Lighthill wave over the baseline);
* :func:`mean_speed` (m/s), :func:`stride_length` (m per tail beat, U/f),
  :func:`strouhal` (``f A / U``, A the peak-to-peak tail excursion, m),
  :func:`cost_of_transport` (``E/(m g d)``, dimensionless, E the positive
  mechanical work of the servos — electrical losses are not modelled);
* :func:`froude_efficiency` — eq 5 from simulated tail kinematics:
  ``W = ∂h/∂t`` (lateral tail-tip speed in the frame translating with the
  mean swimming direction), ``h_x`` the tail slope in that frame,
  ``V = W + U h_x``, ``ηf = 1 − ½ mean(V²)/mean(W V)``;
  :func:`chain_froude_efficiency` the same formula on the chain's *intended*
  kinematics (joint angles, head held on a straight line at U: no recoil);
  :func:`lighthill_efficiency` the small-amplitude continuous-wave estimate
  ``(1 + U/c)/2``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from symfish.infra.errors import BadValue, SimulationError

__all__ = [
    "path_length",
    "straight_distance",
    "deviation_percent",
    "performance_index",
    "mean_speed",
    "stride_length",
    "strouhal",
    "cost_of_transport",
    "froude_efficiency",
    "lighthill_efficiency",
    "tail_excursion",
    "tail_excursions",
    "chain_froude_efficiency",
]

G = 9.81


Points = Sequence[Sequence[float]] | np.ndarray


def _points(xy: Points, name: str = "xy", least: int = 2, dims: tuple[int, ...] = (2,)) -> np.ndarray:
    a = np.asarray(xy, dtype=float)
    if a.ndim != 2 or a.shape[1] not in dims or a.shape[0] < least or not np.isfinite(a).all():
        what = " or ".join({2: "(x, y)", 3: "(x, y, z)"}[d] for d in dims)
        raise SimulationError(
            f"{name} must be at least {least} finite {what} points",
            [BadValue(name, getattr(a, "shape", None), f"shape (N ≥ {least}, {' or '.join(map(str, dims))})")],
        )
    return a


def path_length(xy: Sequence[Sequence[float]] | np.ndarray) -> float:
    """Eq 18: the summed segment lengths of a polyline of (x, y) or (x, y, z) points (m)."""
    a = _points(xy, dims=(2, 3))
    if a.shape[1] == 2:
        return float(np.hypot(*np.diff(a, axis=0).T).sum())
    return float(np.linalg.norm(np.diff(a, axis=0), axis=1).sum())


def straight_distance(start: Sequence[float], end: Sequence[float]) -> float:
    """Euclidean distance between two points (m): (x, y), or (x, y, z) when both have three."""
    if len(start) == 3 and len(end) == 3:
        return float(np.linalg.norm(np.asarray(end, dtype=float) - np.asarray(start, dtype=float)))
    return float(np.hypot(end[0] - start[0], end[1] - start[1]))


def deviation_percent(xy: Points, start: Sequence[float] | None = None, end: Sequence[float] | None = None) -> float:
    """Excess of the path over the straight line, in % (start/end default to the path's ends)."""
    a = _points(xy, dims=(2, 3))
    d = straight_distance(a[0] if start is None else start, a[-1] if end is None else end)
    if d <= 0:
        raise SimulationError("deviation undefined: start and end coincide")
    return (path_length(a) - d) / d * 100.0


def performance_index(d_without: float, d_with: float, d_total: float | None = None) -> float:
    """Eq 17, ``(d_without − d_with)/d_total`` (1); ``d_total`` defaults to ``d_without``."""
    total = d_without if d_total is None else d_total
    if not total > 0:
        raise SimulationError(
            "performance index needs a positive total distance", [BadValue("d_total", total, "> 0 (m)")]
        )
    return (d_without - d_with) / total


def mean_speed(
    t: Sequence[float] | np.ndarray, xy: Sequence[Sequence[float]] | np.ndarray, t_from: float | None = None
) -> float:
    """Net displacement over elapsed time from ``t_from`` (default: the start) to the end (m/s)."""
    ta, a = np.asarray(t, dtype=float), _points(xy, dims=(2, 3))
    i = 0 if t_from is None else int(np.searchsorted(ta, t_from))
    if i >= len(ta) - 1 or ta[-1] <= ta[i]:
        raise SimulationError("mean speed needs samples spanning a positive time")
    return straight_distance(a[i], a[-1]) / (ta[-1] - ta[i])


def _finite(**values: float) -> None:
    bad = [BadValue(k, v, "a finite number") for k, v in values.items() if not np.isfinite(v)]
    if bad:
        raise SimulationError("metric inputs must be finite", bad)


def stride_length(U: float, f: float) -> float:
    """Distance per tail beat U/f (m)."""
    _finite(U=U, f=f)
    if not f > 0:
        raise SimulationError("stride length needs f > 0", [BadValue("f", f, "> 0 (Hz)")])
    return U / f


def tail_excursion(tip_xy: np.ndarray, ref_xy: np.ndarray) -> float:
    """Peak-to-peak lateral excursion (m) of the tail tip about the swimming line.

    The line runs along ``ref_xy`` (e.g. the COM path) from its first point to its last;
    the excursion is the range of the tip's offset normal to it.
    """
    tip, ref = _points(tip_xy, "tip_xy"), _points(ref_xy, "ref_xy")
    _direction(ref)  # raises where the path has no net direction
    return float(tail_excursions(tip[None], ref[None])[0])


def tail_excursions(tip_xy: np.ndarray, ref_xy: np.ndarray) -> np.ndarray:
    """:func:`tail_excursion` of many swims at once (m): ``tip_xy`` and ``ref_xy`` of shape
    (swims, N, 2), each ``ref_xy`` path with a net direction; the same bits per swim as one at a
    time (element-wise arithmetic, no reduction across swims)."""
    d = ref_xy[:, -1] - ref_xy[:, 0]
    e = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    offset = tip_xy - ref_xy
    lateral = offset[..., 0] * -e[:, None, 1] + offset[..., 1] * e[:, None, 0]
    return lateral.max(axis=1) - lateral.min(axis=1)


def strouhal(f: float, A: float, U: float) -> float:
    """St = f A / U (1): f (Hz), A peak-to-peak tail excursion (m), U (m/s)."""
    _finite(f=f, A=A, U=U)
    if not U > 0:
        raise SimulationError("Strouhal number needs U > 0", [BadValue("U", U, "> 0 (m/s)")])
    return f * A / U


def cost_of_transport(energy_J: float, mass_kg: float, distance_m: float) -> float:
    """Dimensionless cost of transport E/(m g d)."""
    _finite(energy_J=energy_J, mass_kg=mass_kg, distance_m=distance_m)
    if not (mass_kg > 0 and distance_m > 0):
        raise SimulationError("cost of transport needs positive mass and distance")
    return energy_J / (mass_kg * G * distance_m)


def _direction(xy: np.ndarray) -> np.ndarray:
    d = xy[-1] - xy[0]
    if np.hypot(*d) == 0:
        raise SimulationError("the path has no net direction")
    return d / np.hypot(*d)


def froude_efficiency(t: np.ndarray, tip_xy: np.ndarray, tail_axis: np.ndarray, ref_xy: np.ndarray) -> float:
    """Eq 5 from simulated kinematics over whole samples ``t`` (use whole periods).

    ``tip_xy`` tail-tip positions (N×2, m), ``tail_axis`` unit headward axis
    of the last link (N×2), ``ref_xy`` the COM path (N×2, m) giving the mean
    swimming direction and speed U.
    """
    ta, ref = np.asarray(t, dtype=float), _points(ref_xy, "ref_xy", 3)
    e = _direction(ref)
    n = np.array([-e[1], e[0]])
    U = float((ref[-1] - ref[0]) @ e / (ta[-1] - ta[0]))
    y = np.asarray(tip_xy) @ n
    W = np.gradient(y, ta)
    ax = np.asarray(tail_axis)
    h_x = -(ax @ n) / (ax @ e)  # ∂h/∂x with x running tailward
    V = W + U * h_x
    wv = float(np.mean(W * V))
    if not abs(wv) > 0:
        raise SimulationError("Froude efficiency undefined: the tail does no work")
    return 1.0 - 0.5 * float(np.mean(V * V)) / wv


def lighthill_efficiency(U: float, f: float, wavelength_m: float) -> float:
    """Small-amplitude estimate ``(1 + U/c)/2`` with wave speed ``c = f λ`` (m/s)."""
    _finite(U=U, f=f, wavelength_m=wavelength_m)
    if not (f > 0 and wavelength_m > 0):
        raise SimulationError("the wave speed f·λ must be > 0", [BadValue("f·λ", f * wavelength_m, "> 0 (m/s)")])
    return 0.5 * (1.0 + U / (f * wavelength_m))


def chain_froude_efficiency(t: np.ndarray, q_joints: np.ndarray, lengths_m: Sequence[float], U: float) -> float:
    """Eq 5 on a planar yaw chain's own kinematics: head on the x axis moving at U (m/s).

    ``q_joints`` (N×n, rad) relative joint angles; ``lengths_m`` the n links
    behind the head (m), each extending tailward from its joint.
    """
    ta, q = np.asarray(t, dtype=float), np.atleast_2d(np.asarray(q_joints, dtype=float))
    phi = np.cumsum(q, axis=1)
    lengths = np.asarray(lengths_m, dtype=float)
    tip = -np.stack([(lengths * np.cos(phi)).sum(1), (lengths * np.sin(phi)).sum(1)], axis=1)
    tip[:, 0] += U * ta
    ref = np.c_[U * ta, np.zeros_like(ta)]
    axis = np.c_[np.cos(phi[:, -1]), np.sin(phi[:, -1])]
    return froude_efficiency(ta, tip, axis, ref)
