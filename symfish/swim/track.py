"""A swim as labelled data: every link's pose over time, and the xarray Dataset of one or many swims.

:func:`link_track` evaluates the compiled ``link_poses`` at every sample of a
:class:`~symfish.swim.simulate.SwimResult` (one mapped call) and keeps what
an animation needs: each link's geometric centre (m), heading (rad, its x
axis, pointing headward), length and span (m). :func:`swim_dataset` turns a
swim (or a family → swim mapping, stacked along ``family`` and padded with
NaN after a swim's last sample) into a Dataset on ``time_s``, ``link`` and
``joint``; it is what ``swim --format nc`` and ``p2p --format nc`` save and
what ``symfish animate`` reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from symfish.compile.functionset import Dynamics
from symfish.model.fish import FishModel
from symfish.swim.result import SwimResult

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["LinkTrack", "link_track", "swim_dataset"]


@dataclass(frozen=True)
class LinkTrack:
    """Per sample and link: ``centre`` (N×n×2, m), ``angle`` (N×n, rad: heading of the link's
    x axis seen from above); per link: names, sizes (m: length, ``span_m`` the vertical
    extent, ``width_m`` the extent across the flow). On a 6-DOF base also ``centre_z``
    (N×n, m, up) and ``elevation`` (N×n, rad: the x axis above the horizontal)."""

    names: tuple[str, ...]
    joints: tuple[str, ...]
    length_m: np.ndarray
    span_m: np.ndarray
    centre: np.ndarray
    angle: np.ndarray
    width_m: np.ndarray | None = None
    centre_z: np.ndarray | None = None
    elevation: np.ndarray | None = None


def link_track(model: FishModel, dyn: Dynamics, result: SwimResult) -> LinkTrack:
    """The pose of every link at every sample of ``result`` (planar: x, y and heading): the centre of its own
    extent (:attr:`~symfish.model.Link.body_centre_m`), its length and section."""
    n, nl = len(result.t), len(model.links)
    poses = dyn.functions["link_poses"].map(n)
    _o, rot, _com, centre = (np.asarray(a) for a in poses(result.q.T))
    centre3 = centre.reshape(3, n, nl)
    rot = rot.reshape(3, n, 3 * nl)
    axis_x = rot[:, :, 0::3]  # each link's x axis (3 × N × n)
    for i, link in enumerate(model.links):  # a wetted part off the link's middle: draw the link's own extent
        if link.wetted_length_m is not None:
            centre3[:, :, i] += axis_x[:, :, i] * (link.body_centre_m[0] - link.centre_m[0])
    angle = np.arctan2(axis_x[1], axis_x[0])
    spatial = result.n_base == 6
    return LinkTrack(
        tuple(link.name for link in model.links),
        tuple(j.name for j in model.joints),
        np.array([link.length_m for link in model.links]),
        np.array([link.span_m for link in model.links]),
        centre3[:2].transpose(1, 2, 0),
        angle,
        np.array([link.section_m[0] for link in model.links]),
        centre3[2] if spatial else None,
        np.arcsin(np.clip(axis_x[2], -1.0, 1.0)) if spatial else None,
    )


def _series(r: SwimResult, track: LinkTrack) -> dict[str, tuple[tuple[str, ...], np.ndarray, str, str]]:
    nb = r.n_base
    T, J, K = ("time_s",), ("time_s", "joint"), ("time_s", "link")
    spatial = (
        {}
        if r.com.shape[1] == 2
        else {
            "com_z": (T, r.com[:, 2], "m", "centre of mass z (up)"),
            "tip_z": (T, r.tip[:, 2], "m", "tail tip z (up)"),
            "pitch": (T, r.attitude[:, 1], "rad", "head pitch (Z-Y-X Euler)"),
            "roll": (T, r.attitude[:, 2], "rad", "head roll (Z-Y-X Euler)"),
        }
    )
    if track.centre_z is not None:
        spatial["link_z"] = (K, track.centre_z, "m", "link centre z (up)")
        spatial["link_elevation"] = (K, track.elevation, "rad", "link x axis above the horizontal")
    return {
        **{
            "com_x": (T, r.com[:, 0], "m", "centre of mass x"),
            "com_y": (T, r.com[:, 1], "m", "centre of mass y"),
            "tip_x": (T, r.tip[:, 0], "m", "tail tip x"),
            "tip_y": (T, r.tip[:, 1], "m", "tail tip y"),
            "heading": (T, r.heading, "rad", "head yaw"),
            "servo_power": (T, r.servo_power, "W", "servo power (all joints)"),
            "joint_angle": (J, r.q[:, nb:], "rad", "joint angle"),
            "joint_torque": (J, r.tau, "N m", "servo torque"),
            "link_x": (K, track.centre[:, :, 0], "m", "link centre x"),
            "link_y": (K, track.centre[:, :, 1], "m", "link centre y"),
            "link_angle": (K, track.angle, "rad", "link heading (x axis, headward)"),
        },
        **spatial,
    }


def _pad(values: np.ndarray, n: int) -> np.ndarray:
    out = np.full((n, *values.shape[1:]), np.nan)
    out[: len(values)] = values
    return out


def swim_dataset(
    swims: SwimResult | Mapping[str, SwimResult], tracks: LinkTrack | Mapping[str, LinkTrack], attrs: dict
) -> xr.Dataset:
    """One swim on (``time_s``, ``link``, ``joint``), or several stacked along ``family``.

    Several swims share the ``time_s`` axis of the longest; after its last
    sample a shorter swim's values are NaN (``n_samples`` gives each length).
    """
    import xarray as xr

    single = isinstance(swims, SwimResult)
    runs = {"": swims} if single else dict(swims)
    tracks = {"": tracks} if single else dict(tracks)
    first = next(iter(tracks.values()))
    n = max(len(r.t) for r in runs.values())
    longest = max(runs.values(), key=lambda r: len(r.t))
    parts = {k: _series(r, tracks[k]) for k, r in runs.items()}
    data = {}
    for name, (dims, _v, units, long) in next(iter(parts.values())).items():
        if single:
            values, full = parts[""][name][1], dims
        else:
            values = np.stack([_pad(parts[k][name][1], n) for k in runs])
            full = ("family", *dims)
        data[name] = (full, values, {"units": units, "long_name": long})
    data["link_length"] = ("link", first.length_m, {"units": "m", "long_name": "link length"})
    data["link_span"] = ("link", first.span_m, {"units": "m", "long_name": "link span (vertical)"})
    if first.width_m is not None:
        data["link_width"] = ("link", first.width_m, {"units": "m", "long_name": "link width (across the flow)"})
    coords = {
        "time_s": ("time_s", longest.t, {"units": "s", "long_name": "time"}),
        "link": ("link", list(first.names)),
        "joint": ("joint", list(first.joints)),
    }
    if not single:
        coords["family"] = ("family", list(runs))
        data["n_samples"] = (
            "family",
            np.array([len(r.t) for r in runs.values()], dtype=np.int32),
            {"units": "1", "long_name": "samples of this swim (NaN after them)"},
        )
        attrs = {**attrs, "missing": "NaN after a swim's last sample (n_samples)"}
    return xr.Dataset(data, coords=coords, attrs=attrs)
