"""A link's wetted length (``[[links]] wetted_length_m``): the water loads act on that part of the axis only.

A model that gives none swims as before; one whose wetted length is the whole
link gives the same loads; a shorter wetted part scales strip theory's
entrained water and the resistive loads by its length, keeps the
trailing-edge force at the tail tip, and the reader refuses a wetted part
off its link or, on the last link, short of the tip.
"""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.derive.params import entrained_water
from symfish.infra.errors import ModelError
from symfish.model import load_model
from symfish.model.read import bundled_model_path, parse_model
from symfish.water.hydro import HydroOptions, build_hydro
from symfish.water.skin_friction import laminar_factor, link_span_m


def _with_links(model, tag: str, **per_link: dict):
    links = list(model.links)
    for i, changes in per_link.items():
        links[int(i)] = dataclasses.replace(links[int(i)], **changes)
    return dataclasses.replace(model, links=tuple(links), sha256=f"{model.sha256}:{tag}")


@pytest.fixture(scope="module")
def srl():
    """srl_tendon_fish with every link wetted all along (its file wets only the fin plate of the last link)."""
    bundled = load_model("srl_tendon_fish")
    fin = bundled.links[-1]
    whole = dataclasses.replace(fin, wetted_length_m=None, centre_m=(fin.length_m / 2, 0.0, 0.0))
    model = dataclasses.replace(bundled, links=bundled.links[:-1] + (whole,), sha256=f"{bundled.sha256}:whole")
    return model, build_dynamics(model)


def _state(dyn, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = 0.3 * rng.standard_normal(dyn.n_q)
    dq = 0.2 * rng.standard_normal(dyn.n_q)
    dq[0] = 0.15  # swimming forward
    return q, dq


def test_wetted_length_of_the_whole_link_changes_no_load(srl) -> None:
    """Every link's wetted length given as its own length: the same generalised water force."""
    model, dyn = srl
    every = {str(i): {"wetted_length_m": link.length_m} for i, link in enumerate(model.links)}
    whole = _with_links(model, "wetted=length", **every)
    assert all(link.wetted_m == link.length_m for link in whole.links)
    opts = HydroOptions()
    f0, f1 = build_hydro(model, dyn, opts), build_hydro(whole, dyn, opts)
    for seed in range(3):
        q, dq = _state(dyn, seed)
        np.testing.assert_allclose(np.array(f1(q, dq)), np.array(f0(q, dq)), rtol=1e-12, atol=1e-15)
    for i in range(len(model.links)):
        assert entrained_water(whole, i) == entrained_water(model, i)
        assert laminar_factor(whole, i) == pytest.approx(laminar_factor(model, i), rel=1e-12)


def test_strip_water_and_resistive_loads_scale_with_the_wetted_length(srl) -> None:
    """A tail link wetted over a third of its length: a third of strip theory's added mass, a 27th of its
    yaw added inertia about the centre (``m ℓ²/12 ∝ ℓ³``), and its friction stations on that third, centred."""
    model, _ = srl
    link = model.links[2]
    w = link.length_m / 3.0
    short = _with_links(model, "wetted=1/3", **{"2": {"wetted_length_m": w}})
    full, part = entrained_water(model, 2), entrained_water(short, 2)
    assert part.mass_y == pytest.approx(full.mass_y / 3.0, rel=1e-14)
    assert part.inertia_z == pytest.approx(full.inertia_z / 27.0, rel=1e-14)
    xa, xb = link_span_m(model, 2)
    sa, sb = link_span_m(short, 2)
    assert sb - sa == pytest.approx(w, rel=1e-12)
    mid = xa + link.length_m - link.centre_m[0]  # arc length from the nose to the centre
    assert (sa + sb) / 2 == pytest.approx(mid, abs=1e-12)
    assert xa <= sa < sb <= xb


def test_the_fins_wetted_part_keeps_the_trailing_edge_at_the_tip(srl) -> None:
    """The fin link wetted over its last 0.06 m (centre moved there): the trailing-edge force still acts at
    the tail tip — the same force as the whole link's for the same tip motion when only the trailing edge
    is on (its masses depend on the section, not on the length, without ``fin_added_mass``)."""
    model, dyn = srl
    plain = dataclasses.replace(model, water=dataclasses.replace(model.water, terms=()), sha256=f"{model.sha256}:plain")
    fin = _with_links(plain, "fin=0.06", **{"5": {"wetted_length_m": 0.06, "centre_m": (0.03, 0.0, 0.0)}})
    opts = HydroOptions(drag=False, friction=False)
    dyn_fin = build_dynamics(fin)  # the centre of the link's water moved: its kinematics are the new model's
    f0, f1 = build_hydro(plain, dyn, opts), build_hydro(fin, dyn_fin, opts)
    for seed in range(3):
        q, dq = _state(dyn, seed)
        np.testing.assert_allclose(np.array(f1(q, dq)), np.array(f0(q, dq)), rtol=1e-12, atol=1e-15)
    drag_only = HydroOptions(trailing_edge=False, friction=False)
    q, dq = _state(dyn, 7)
    short, whole = build_hydro(fin, dyn_fin, drag_only)(q, dq), build_hydro(plain, dyn, drag_only)(q, dq)
    assert not np.allclose(np.array(short), np.array(whole), rtol=1e-3)


def _text(**link5: object) -> dict:
    data = tomllib.loads(bundled_model_path("srl_tendon_fish").read_text(encoding="utf-8"))
    data["links"][5].update(link5)
    return data


def test_reader_takes_the_wetted_length_and_refuses_one_off_the_link_or_short_of_the_tip() -> None:
    m = parse_model(_text(wetted_length_m=0.06, centre_m=[0.03, 0.0, 0.0]))
    assert m.links[5].wetted_m == 0.06 and m.links[4].wetted_m == m.links[4].length_m
    cases = [
        # 0.04 ± 0.05 passes the tip (x = 0): off the link, reported once (not again by the tip rule)
        ({"wetted_length_m": 0.10, "centre_m": [0.04, 0.0, 0.0]}, ("0.1", "must lie on the link", "length_m = 0.073")),
        # on the link, but the fin would end 0.01 m ahead of the tip
        ({"wetted_length_m": 0.04, "centre_m": [0.03, 0.0, 0.0]}, ("0.04", "tail tip", "= 0.01 m")),
        # the reader's own refusal, and nothing more about a value the user never wrote
        ({"wetted_length_m": -0.01}, ("-0.01", "in (0, 100]")),
        ({"wetted_length_m": 0.06, "centre_m": [0.03, "x", 0.0]}, ("links[5].centre_m",)),
    ]
    for changes, words in cases:
        with pytest.raises(ModelError) as err:
            parse_model(_text(**changes))
        assert len(err.value.problems) == 1, err.value.problems
        text = str(err.value.problems[0])
        assert all(w in text for w in words), text
        assert "links[5]." in text


def test_bundled_fin_plate_spans_its_last_0_06_m_and_its_link_is_drawn_whole() -> None:
    """srl_tendon_fish's fin: wetted over 0.491–0.551 m of arc (the link's 0.478–0.551 m: 0.013 m unwetted
    behind the last hinge), its link drawn and exported over the whole 0.073 m."""
    model = load_model("srl_tendon_fish")
    xa, xb = link_span_m(model, 5)
    assert (xa, xb) == pytest.approx((0.491, 0.551), abs=1e-12)
    fin = model.links[5]
    assert fin.body_centre_m == (0.0365, 0.0, 0.0) and fin.centre_m == (0.03, 0.0, 0.0)
    assert all(link.body_centre_m == link.centre_m for link in model.links[:5])


def test_cross_flow_drag_of_a_translating_link_scales_with_its_wetted_length(srl) -> None:
    """The whole fish sliding sideways at V (no rotation, no axial speed): each link's cross-flow drag is
    ``−½ ρ Cd s |V| V ℓ_wetted`` — a third of a link wetted over a third of it."""
    model, dyn = srl
    plain = dataclasses.replace(model, water=dataclasses.replace(model.water, terms=()), sha256=f"{model.sha256}:p")
    short = _with_links(plain, "wetted=1/3 drag", **{"2": {"wetted_length_m": plain.links[2].length_m / 3.0}})
    opts = HydroOptions(trailing_edge=False, friction=False, eps_m_s=1e-9)
    V = 0.2
    dq = np.zeros(dyn.n_q)
    dq[1] = V
    q = np.zeros(dyn.n_q)
    full, part = (float(np.array(build_hydro(m, dyn, opts)(q, dq)).ravel()[1]) for m in (plain, short))
    w = plain.water
    per_length = -0.5 * w.density_kg_m3 * w.drag_coefficient * plain.links[2].span_m * V * V
    assert full - part == pytest.approx(per_length * plain.links[2].length_m * 2.0 / 3.0, rel=1e-9)
    assert full == pytest.approx(
        sum(-0.5 * w.density_kg_m3 * w.drag_coefficient * k.span_m * V * V * k.wetted_m for k in plain.links),
        rel=1e-9,
    )
