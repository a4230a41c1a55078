"""Metrics against hand-computed paths (SPEC §6)."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.infra.errors import SimulationError
from symfish.swim.metrics import (
    cost_of_transport,
    deviation_percent,
    froude_efficiency,
    lighthill_efficiency,
    mean_speed,
    path_length,
    performance_index,
    straight_distance,
    stride_length,
    strouhal,
    tail_excursion,
    tail_excursions,
)


def test_paper_straight_line():
    assert straight_distance((0.5, 0.0297), (0.9, 0.3)) == pytest.approx(0.482765046, abs=1e-9)


def test_eq18_known_polyline():
    # 3-4-5 triangle legs then back: 3 + 4 + 5 = 12
    pts = [(0, 0), (3, 0), (3, 4), (0, 0)]
    assert path_length(pts) == pytest.approx(12.0)
    assert path_length(np.array(pts)) == pytest.approx(12.0)


def test_deviation_of_a_detour():
    pts = [(0.0, 0.0), (0.5, 0.5), (1.0, 0.0)]  # two legs of √0.5 each over a 1 m chord
    assert deviation_percent(pts) == pytest.approx((2 * np.sqrt(0.5) - 1) * 100)
    straight = [(0.5, 0.0297), (0.7, 0.16485), (0.9, 0.3)]
    assert deviation_percent(straight) == pytest.approx(0.0, abs=1e-9)


def test_performance_index_eq17():
    assert performance_index(1.2, 1.0) == pytest.approx(0.2 / 1.2)
    assert performance_index(1.2, 1.0, d_total=2.0) == pytest.approx(0.1)
    with pytest.raises(SimulationError):
        performance_index(0.0, 1.0)


def test_speed_stride_strouhal_cot():
    t = np.linspace(0, 2, 21)
    xy = np.c_[0.1 * t, np.zeros_like(t)]
    assert mean_speed(t, xy) == pytest.approx(0.1)
    assert mean_speed(t, xy, t_from=1.0) == pytest.approx(0.1)
    assert stride_length(0.2, 2.0) == pytest.approx(0.1)
    assert strouhal(1.0, 0.05, 0.2) == pytest.approx(0.25)
    assert cost_of_transport(9.81, 1.0, 2.0) == pytest.approx(0.5)


def test_tail_excursion_about_a_slanted_line():
    t = np.linspace(0, 1, 401)
    e = np.array([np.cos(0.3), np.sin(0.3)])
    n = np.array([-e[1], e[0]])
    ref = np.outer(t, e)
    tip = ref + np.outer(0.02 * np.sin(2 * np.pi * 3 * t), n)
    assert tail_excursion(tip, ref) == pytest.approx(0.04, rel=1e-3)


def test_tail_excursions_of_a_stack_are_each_swims_own_bits():
    """Swims along three headings (one against the x axis), stacked: each row of
    ``tail_excursions`` is the range of the tip's offset normal to its line, whatever its offset
    along the line, and ``tail_excursion`` of that swim alone, bit for bit; a path that does not
    move is refused."""
    rng = np.random.default_rng(3)
    t = np.linspace(0, 1, 201)
    refs, tips, want = [], [], []
    for angle in (0.3, 2.0, -2.9):
        e = np.array([np.cos(angle), np.sin(angle)])
        normal, along = rng.normal(scale=0.02, size=len(t)), rng.normal(scale=0.05, size=len(t))
        refs.append(np.outer(t, e))
        tips.append(refs[-1] + np.outer(normal, [-e[1], e[0]]) + np.outer(along, e))
        want.append(np.ptp(normal))
    got = tail_excursions(np.stack(tips), np.stack(refs))
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert got.tolist() == [tail_excursion(tip, ref) for tip, ref in zip(tips, refs, strict=True)]
    with pytest.raises(SimulationError, match="no net direction"):
        tail_excursion(tips[0], np.zeros((len(t), 2)))


def test_froude_efficiency_of_a_travelling_wave():
    """A rigid tail plate following h = a sin(kx − ωt) gives (1 + U/c)/2 exactly."""
    U, f, lam, a = 0.2, 1.5, 0.4, 0.03
    k, w = 2 * np.pi / lam, 2 * np.pi * f
    t = np.linspace(0, 4 / f, 4001)[:-1]
    x_tail = 0.45
    ref = np.c_[U * t, np.zeros_like(t)]
    tip = np.c_[U * t - x_tail, a * np.sin(k * x_tail - w * t)]
    hx = a * k * np.cos(k * x_tail - w * t)
    axis = np.c_[np.ones_like(t), -hx] / np.sqrt(1 + hx**2)[:, None]  # headward axis
    eta = froude_efficiency(t, tip, axis, ref)
    assert eta == pytest.approx(lighthill_efficiency(U, f, lam), abs=2e-3)


def test_bad_input_raises():
    with pytest.raises(SimulationError):
        path_length([(0, 0)])
    with pytest.raises(SimulationError):
        path_length([(0, 0), (np.nan, 1)])


def test_path_length_in_3d() -> None:
    """Eq 18 in 3-D: segment lengths √(Δx² + Δy² + Δz²); a planar path is unchanged."""
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 2.0], [1.0, 2.0, 5.0]])
    assert path_length(pts) == pytest.approx(6.0, rel=1e-15)
    assert path_length(pts[:, :2]) == pytest.approx(np.sqrt(5.0), rel=1e-15)
    assert straight_distance(pts[0], pts[2]) == pytest.approx(np.sqrt(30.0), rel=1e-15)
    assert deviation_percent(pts) == pytest.approx((6.0 - np.sqrt(30.0)) / np.sqrt(30.0) * 100)
    with pytest.raises(SimulationError, match=r"\(x, y\) or \(x, y, z\)"):
        path_length(np.zeros((3, 4)))
