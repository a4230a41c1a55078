"""Entries of D and c that can be computed by hand (SPEC §2), water on and off.

At rest with every frame aligned (q = 0) the paper fish lies along world x:
a base velocity along x moves every link axially (no added mass along the
axis), one along y moves every link laterally (Lighthill added mass
``Cm ¼ π ρ s² ℓ`` per link). The weight enters c through ``P = Σ g (m − ρV) z``.
Tolerance: 1e-12 relative.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from symfish.compile.rnea import model_chain
from symfish.derive.params import NEUTRAL_RTOL, chain_parameters, net_weight
from symfish.model import FishModel, load_model
from tests.helpers.derive import chain_model, compiled, evaluate


def _lateral_added_mass(model: FishModel) -> float:
    w = model.water
    return sum(
        w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3 * link.span_m**2 * link.length_m
        for link in model.links
    )


@pytest.mark.parametrize("name", ["paper_fish", "fish_4link"])
def test_translational_entries_of_D_at_rest(name: str) -> None:
    model = load_model(name)
    q = np.zeros(model.n_q)
    D_water = evaluate(compiled(model, water=True).mass_matrix, q)
    D_dry = evaluate(compiled(model, water=False).mass_matrix, q)
    m = model.total_mass_kg
    ma = _lateral_added_mass(model)
    assert ma > 0.1 * m  # the water is a large part of the lateral inertia
    assert D_dry[0, 0] == pytest.approx(m, rel=1e-12)
    assert D_dry[1, 1] == pytest.approx(m, rel=1e-12)
    assert D_water[0, 0] == pytest.approx(m, rel=1e-12)  # nothing along the body axis
    assert D_water[1, 1] == pytest.approx(m + ma, rel=1e-12)
    assert D_water[0, 1] == pytest.approx(0.0, abs=1e-14)


def test_added_mass_turns_with_the_fish() -> None:
    """Yawed by 90°, the fish lies along world y: the added mass moves to D[0, 0]."""
    model = load_model("paper_fish")
    q = np.zeros(model.n_q)
    q[2] = math.pi / 2
    D = evaluate(compiled(model, water=True).mass_matrix, q)
    m, ma = model.total_mass_kg, _lateral_added_mass(model)
    assert D[0, 0] == pytest.approx(m + ma, rel=1e-12)
    assert D[1, 1] == pytest.approx(m, rel=1e-12)


@pytest.mark.parametrize("water", [True, False])
def test_weight_and_buoyancy_in_c(water: bool) -> None:
    """6-DOF chain: ∂P/∂z = g Σ (m − ρV) with water, g Σ m without (N)."""
    model = chain_model(2, "6dof", seed=81)
    q = np.random.default_rng(0).uniform(-1.0, 1.0, model.n_q)
    c = evaluate(compiled(model, water=water).gravity, q).ravel()
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    net = sum(link.mass_kg - (rho * link.volume_m3 if water else 0.0) for link in model.links)
    assert c[2] == pytest.approx(g * net, rel=1e-12)
    assert c[0] == 0.0 and c[1] == 0.0  # horizontal position does not change P


def test_a_neutrally_buoyant_link_carries_no_weight() -> None:
    """paper_fish_3d's links displace their own mass (0.07 kg against 1000 kg/m³ × 7e-5 m³, which
    differ by rounding): their net weight is exactly 0 in the derivation's and the passes' parameters,
    so no pass computes a weight term of theirs; a real imbalance of 1e-9 keeps ``g (m − ρV)``."""
    model = load_model("paper_fish_3d")
    g, rho = model.water.gravity_m_s2, model.water.density_kg_m3
    rounding = [i for i, link in enumerate(model.links) if link.mass_kg != rho * link.volume_m3]
    assert rounding  # the bundled file has links whose m and ρV differ in the last bits
    for i, link in enumerate(model.links):
        assert abs(link.mass_kg - rho * link.volume_m3) <= NEUTRAL_RTOL * link.mass_kg
        assert net_weight(model, i) == 0.0
        assert net_weight(model, i, water=False) == g * link.mass_kg
    assert all(b.weight == 0 for b in chain_parameters(model).bodies)
    assert all(b.weight_N == 0.0 for b in model_chain(model)[1])
    heavier = dataclasses.replace(model.links[1], volume_m3=model.links[1].volume_m3 * (1 - 1e-9))
    model = dataclasses.replace(model, links=(model.links[0], heavier, *model.links[2:]))
    assert net_weight(model, 1) == g * (heavier.mass_kg - rho * heavier.volume_m3) > 0.0
    assert model_chain(model)[1][1].weight_N == net_weight(model, 1)
