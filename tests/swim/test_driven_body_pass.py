"""A planar servo-driven swim in the model's own still water takes ``bias − Q`` from the head-frame
pass (linear in the links) instead of the derived bias and generalised water, and its accelerations
from the chain's articulated-body pass in its plane instead of factorising ``D``: the same
accelerations to rounding, and each pass is taken only where it agrees with the derived terms."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from symfish.compile.rnea import model_chain, rnea_body_chain
from symfish.swim import compose
from symfish.swim.compose import _body_pass_agrees, _planar_articulated_chain, swim_water
from symfish.swim.equations import PlanarEquations
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.waves import DEFAULT_WAVE

FOUR_JOINT = str(Path(__file__).resolve().parents[1] / "data" / "four_joint_fish.toml")
SLIM5 = str(Path(__file__).resolve().parents[2] / "ocp" / "models" / "slim5.toml")  # a 5-joint design


@pytest.mark.parametrize("model", ["paper_fish", FOUR_JOINT])
def test_the_pass_gives_the_derived_accelerations(model):
    fish = build_fish(model, mode="torque")
    dyn, nb = fish.dyn, fish.dyn.n_base
    nj = dyn.n_q - nb
    water = swim_water(fish.model, dyn, None, False)
    body = rnea_body_chain(*model_chain(fish.model))
    q, dq, tau = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q), ca.SX.sym("tau", nj)
    derived = PlanarEquations(dyn, water, ca.SX(0, 1), level=True)
    passed = dataclasses.replace(derived, body=body)
    fns = [ca.Function("a", [q, dq, tau], [e.driven(q, dq, tau)[0]]) for e in (derived, passed)]
    assert fns[1].n_instructions() < fns[0].n_instructions()  # the pass is the one taken
    rng = np.random.default_rng(3)
    for _ in range(5):
        args = (rng.uniform(-1, 1, dyn.n_q), 0.3 * rng.normal(size=dyn.n_q), 0.05 * rng.normal(size=nj))
        want, got = (np.asarray(f(*args)).ravel() for f in fns)
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()


def test_a_pass_that_disagrees_is_not_taken():
    """The dry chain's pass (no entrained water in the links' inertias) is refused, the wet one taken."""
    fish = build_fish("paper_fish", mode="torque")
    water = swim_water(fish.model, fish.dyn, None, False)
    wet = PlanarEquations(fish.dyn, water, ca.SX(0, 1), level=True, body=rnea_body_chain(*model_chain(fish.model)))
    dry = dataclasses.replace(wet, body=rnea_body_chain(*model_chain(fish.model, water=False)))
    assert _body_pass_agrees(wet) and not _body_pass_agrees(dry)


@pytest.mark.parametrize("model", ["paper_fish", "fish_4link", FOUR_JOINT, "srl_tendon_fish", SLIM5])
def test_the_articulated_pass_gives_the_factorised_swim(model, monkeypatch):
    """The composed servo-driven swim (its right-hand side and servo power) with the articulated
    pass against the same swim factorising ``D``, at states on the gait: equal to 1e-12 of the
    largest entry, in fewer operations."""
    fish = build_fish(model, mode="torque")
    monkeypatch.setattr(compose, "_planar_articulated_chain", lambda spec, eqs: None)
    other = dataclasses.replace(fish.model, sha256=f"test-factorised-{fish.model.name}")  # composed afresh
    factorised = build_fish(other, mode="torque").system
    monkeypatch.undo()
    system = fish.system
    assert system.functions["rhs"].n_instructions() < factorised.functions["rhs"].n_instructions()
    rng = np.random.default_rng(4)
    p = system.params(wave_params(fish.model, SwimWave(DEFAULT_WAVE.family, f_hz=1.1, tail_amplitude_L=0.1)))
    for k in range(4):
        x = np.asarray(system.functions["probe"](1.0 + 0.3 * k, np.zeros(system.n_base), 0.1, p)).ravel()
        x = x + 0.02 * rng.normal(size=x.size)
        for name in ("rhs", "power"):
            got, want = (np.asarray(s.functions[name](x, p)).ravel() for s in (system, factorised))
            assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max(), name


def _equations(model):  # noqa: ANN001, ANN202 - a FishModel; the planar equations compose_swim starts from
    fish = build_fish(model, mode="torque")
    water = swim_water(model, fish.dyn, None, False)
    return PlanarEquations(fish.dyn, water, ca.SX(0, 1), level=True, body=rnea_body_chain(*model_chain(model)))


@pytest.mark.parametrize("coupling", ["com_z", "ixz"])
def test_an_articulated_pass_the_plane_does_not_decouple_is_not_taken(coupling):
    """A link whose mass sits off the fish's plane (its centre of mass, or a product of inertia)
    couples the free chain's motion out of the plane to its motion in it: the free chain's
    articulated pass then disagrees with the planar ``D`` and is refused (wet and dry), while the
    inverse-dynamics pass (the plane's rows of the free chain's forces) still agrees. The bundled
    fish's pass is taken."""
    plain = build_fish("paper_fish", mode="torque").model
    assert _planar_articulated_chain(SimpleNamespace(model=plain), _equations(plain)) is not None
    links = list(plain.links)
    link = links[1]
    if coupling == "com_z":
        links[1] = dataclasses.replace(link, com_m=(link.com_m[0], link.com_m[1], 0.02))
    else:
        inertia = list(link.inertia_kg_m2)
        inertia[4] = 0.3 * inertia[2]
        links[1] = dataclasses.replace(link, inertia_kg_m2=tuple(inertia))
    model = dataclasses.replace(plain, links=tuple(links), sha256=f"test-off-plane-{coupling}")
    eqs = _equations(model)
    assert _body_pass_agrees(eqs)
    assert _planar_articulated_chain(SimpleNamespace(model=model), eqs) is None
    # the refused pass, taken anyway, would swim another fish: the wet chain gives the bundled
    # fish's D accelerations at a turned, bent, moving pose, and other ones with the mass off the plane
    assert _forced_error(plain) <= 1e-12
    assert _forced_error(model) > 1e-6


def _forced_error(model) -> float:  # noqa: ANN001 - a FishModel
    """The largest difference, relative to the largest entry, between the wet chain's articulated
    accelerations and D's at a random pose of ``model``'s planar fish."""
    eqs = _equations(model)
    nq, nb = eqs.dyn.n_q, eqs.dyn.n_base
    rng = np.random.default_rng(2)
    q = ca.SX(np.r_[rng.normal(size=nb), rng.uniform(-0.6, 0.6, nq - nb)])
    dq, tau = ca.SX(0.3 * rng.normal(size=nq)), ca.SX(0.05 * rng.normal(size=nq - nb))
    want = np.asarray(ca.evalf(eqs.driven(q, dq, tau)[0])).ravel()
    forced = dataclasses.replace(eqs, articulated=model_chain(model, water=True))
    got = np.asarray(ca.evalf(forced.driven(q, dq, tau)[0])).ravel()
    return float(np.abs(got - want).max() / np.abs(want).max())
