"""A planar servo-driven swim in the model's own still water takes ``bias − Q`` from the head-frame
pass (linear in the links) instead of the derived bias and generalised water: the same
accelerations to rounding, and the pass is taken only where it agrees with the derived terms."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from symfish.compile.rnea import model_chain, rnea_body_chain
from symfish.swim.compose import _body_pass_agrees, swim_water
from symfish.swim.equations import PlanarEquations
from symfish.swim.fish import build_fish

FOUR_JOINT = str(Path(__file__).resolve().parents[1] / "data" / "four_joint_fish.toml")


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
