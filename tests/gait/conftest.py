"""Fixtures for the gait tests: the paper fish, and a midline the chain can follow exactly."""

from __future__ import annotations

import math

import casadi as ca
import pytest

from symfish.model import FishModel, load_model
from symfish.waves import Wave, make_wave, register_family

POLYLINE = "test-chain-polyline"


@pytest.fixture(scope="session")
def model() -> FishModel:
    """The bundled paper fish (3 links, 2 yaw joints)."""
    return load_model("paper_fish")


def _register_polyline(model: FishModel) -> None:
    """A midline drawn by the chain itself: h is the chain's polyline at known angles.

    In the wave frame (x from the nose): the head from the nose ``(0, y0)`` at
    yaw ``φ0`` (both 0 unless ``sway``/``yaw`` are set: a recoiling head), then
    the chain's segments at absolute angles φ1 = φ0 + q1, φ2 = φ1 + q2; the
    last segment is extended beyond the tail tip.
    """
    head, l1 = model.links[0].length_m, -model.joints[0].a_m

    def builder(x, t, p, L):
        w = 2 * math.pi * p["f"] * t
        y0, phi0 = p["sway"] * ca.sin(w + 1.3), p["yaw"] * ca.sin(w + 0.4)
        phi1 = phi0 + p["a1"] * ca.sin(w)
        phi2 = phi1 + p["a2"] * ca.sin(w - p["lag"])
        x1, y1 = head * ca.cos(phi0), y0 + head * ca.sin(phi0)
        x2, y2 = x1 + l1 * ca.cos(phi1), y1 + l1 * ca.sin(phi1)
        seg0 = y0 + ca.tan(phi0) * x
        seg1 = y1 + ca.tan(phi1) * (x - x1)
        seg2 = y2 + ca.tan(phi2) * (x - x2)
        return ca.if_else(x <= x1, seg0, ca.if_else(x <= x2, seg1, seg2))

    register_family(
        POLYLINE,
        builder,
        ["a1", "a2", "f", "lag", "sway", "yaw"],
        {"a1": 0.3, "a2": 0.5, "f": 1.1, "lag": 1.0, "sway": 0.0, "yaw": 0.0},
        replace=True,
        roles={"frequency": "f"},
        study=False,
    )


@pytest.fixture(scope="session")
def polyline(model: FishModel) -> Wave:
    """A wave the chain represents exactly (joint angles from :func:`tests.helpers.gait.polyline_angles`)."""
    _register_polyline(model)
    return make_wave(POLYLINE, L=model.body_length_m)


@pytest.fixture(scope="session")
def recoiling(model: FishModel, polyline: Wave) -> Wave:
    """The chain-drawn midline with a swaying (1 cm) and yawing (0.1 rad) head."""
    return polyline.replace(sway=0.01, yaw=0.1)


@pytest.fixture(scope="session")
def cubic(model: FishModel) -> Wave:
    """Lighthill cubic of moderate amplitude: no joint limit is reached."""
    return make_wave("lh-cubic", L=model.body_length_m, c1=0.05, c2=0.01736, c3=0.346, k=2 * math.pi / 0.45, f=1.1)


@pytest.fixture(scope="session")
def big_cubic(model: FishModel) -> Wave:
    """Lighthill cubic with the paper's large coefficients: beyond the angle and speed limits."""
    return make_wave("lh-cubic", L=model.body_length_m, c1=0.2, c2=0.01736, c3=0.346, k=2 * math.pi / 0.45, f=1.1)
