"""Caches keyed by the family's identity, listings without string filters, lists derived from
their one source (issue 24 item 3). Each of the first four failed before the fix."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from symfish.model import load_model
from symfish.waves import (
    FREQUENCY,
    WAVE_NUMBER,
    ParamSpec,
    families,
    family_key,
    get_family,
    make_wave,
    register_family,
    scaled_family,
)

L = 0.45


def _travelling(scale: float):
    def builder(x, t, p, L):  # noqa: ANN001, ANN202
        return scale * p["a"] * x * ca.sin(p["k"] * x - 2 * np.pi * p["f"] * t)

    return builder


def _register(name: str, builder, params=("a", "k", "f")) -> None:  # noqa: ANN001
    specs = {"a": "a", "k": ParamSpec("k", "rad/m", role=WAVE_NUMBER), "f": ParamSpec("f", "Hz", role=FREQUENCY)}
    register_family(
        name, builder, [specs[n] for n in params], {"a": 0.05, "k": 12.0, "f": 1.2}, replace=True, study=False
    )


def _tail(name: str, **extra: float) -> np.ndarray:
    w = make_wave(name, L=L, a=0.05, k=12.0, f=1.2, **extra)
    return w.h(L, np.linspace(0.0, 1.0, 9))


def test_scaled_copy_follows_a_replaced_family():
    _register("test-id-scaled", _travelling(1.0))
    name = scaled_family("test-id-scaled")
    before = _tail(name, gain=1.0)
    _register("test-id-scaled", _travelling(3.0))
    assert scaled_family("test-id-scaled") == name
    np.testing.assert_allclose(_tail(name, gain=1.0), 3.0 * before, rtol=1e-13)
    assert get_family(name).derived_from is get_family("test-id-scaled")


def test_swimmer_cache_follows_a_replaced_family():
    from symfish.swim.fish import SwimWave, build_fish, wave_params

    model = load_model("paper_fish")
    _register("test-id-swim", _travelling(1.0))
    first = build_fish(model, "test-id-swim", mode="torque")
    assert build_fish(model, "test-id-swim", mode="torque") is first  # cached while unchanged
    _register("test-id-swim", _travelling(2.0))
    second = build_fish(model, "test-id-swim", mode="torque")
    assert second is not first
    p = second.system.params(wave_params(model, SwimWave("test-id-swim", 1.2, 1.0)))
    probe = [np.asarray(f.system.functions["probe"](0.9, ca.DM.zeros(3), 0.0, p)).ravel() for f in (first, second)]
    assert not np.allclose(probe[0], probe[1])  # the new swimmer swims the new wave


def test_gait_cache_follows_a_replaced_family_with_the_same_builder():
    """Same builder object, parameters reordered: a cache keyed on id(builder) kept the old order."""
    from symfish.gait.motion import build_joint_motion, evaluate_motion

    model = load_model("paper_fish")
    builder = _travelling(1.0)
    _register("test-id-gait", builder, ("a", "k", "f"))
    t = np.linspace(0.0, 0.8, 5)
    q_old = evaluate_motion(build_joint_motion(model, "test-id-gait"), t, [0.05, 12.0, 1.2])[0]
    key = family_key("test-id-gait")
    _register("test-id-gait", builder, ("f", "a", "k"))
    assert family_key("test-id-gait") != key
    q_new = evaluate_motion(build_joint_motion(model, "test-id-gait"), t, [1.2, 0.05, 12.0])[0]
    np.testing.assert_allclose(q_new, q_old, rtol=1e-12, atol=1e-14)


def test_listing_holds_what_users_may_name():
    scaled_family("lh-cubic")
    names = families()
    assert "lh-cubic*gain" not in names and get_family("lh-cubic*gain").listed is False
    assert "lh-cubic" in names and "lh-cubic+roll" in names


def test_p2p_families_come_from_the_registry():
    from symfish.swim.options import p2p_families

    assert p2p_families()[:5] == ("oscillating-sine", "lh-quadratic", "lh-cubic", "nurbs-quadratic", "nurbs-cubic")
    assert "sinc-literal" not in p2p_families() and "helical" not in p2p_families()
    register_family(
        "test-id-p2p",
        _travelling(1.0),
        ["a", "k", "f"],
        {"a": 0.05, "f": 1.2},
        replace=True,
        roles={FREQUENCY: "f", WAVE_NUMBER: "k"},
    )
    try:
        assert p2p_families()[-1] == "test-id-p2p"  # a new family enters the study
    finally:
        register_family("test-id-p2p", _travelling(1.0), ["a", "k", "f"], replace=True, study=False)
    assert "test-id-p2p" not in p2p_families()


def test_metric_units_one_source_two_renderings():
    from symfish.cli.swim import metrics_table
    from symfish.studies.free_swim import SwimMetrics
    from symfish.swim.units import METRIC_UNITS, for_people, udunits

    fields = [f.name for f in dataclasses.fields(SwimMetrics)]
    assert sorted(METRIC_UNITS) == sorted(fields)
    assert (udunits("mean_speed_m_s"), for_people("mean_speed_m_s")) == ("m s-1", "m/s")
    assert for_people("stride_L") == "L" and for_people("strouhal") == "1"
    table = metrics_table(SwimMetrics(*range(len(fields))), "t")
    assert list(table.columns[2].cells) == [for_people(n) for n in fields]


def test_rolled_family_follows_a_replaced_parent():
    _register("test-id-parent", _travelling(1.0))
    rolled = get_family("test-id-parent+roll")  # derived on first use
    before = make_wave(rolled.name, L=L, roll=0.0).h(L, 0.3)[0]
    _register("test-id-parent", _travelling(2.0))
    again = get_family("test-id-parent+roll")
    assert again is not rolled and again.derived_from is get_family("test-id-parent")
    assert make_wave(again.name, L=L, roll=0.0).h(L, 0.3)[0] == pytest.approx(2 * before, rel=1e-13)
