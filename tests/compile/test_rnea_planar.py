"""The in-plane RNEA (level planar chains) against the general spatial passes, to rounding.

:func:`symfish.compile.rnea_planar.planar_tau` leaves out the terms that vanish when
every joint axis is vertical; on such chains (bundled planar models, random level
chains with θ0 ≠ 0, a = 0 rows, products of inertia, water on and off) it must give
the general :func:`symfish.compile.rnea.rnea_tau`'s τ to 1e-12 relative, and with
fewer operations. A chain with one tilted axis is not level and keeps the general passes.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.compile.rnea import model_chain, rnea_chain, rnea_tau
from symfish.compile.rnea_planar import is_level_planar, planar_tau
from symfish.compile.spatial_algebra import _joints
from symfish.model import load_model
from tests.helpers.derive import chain_model


def _general(dh, bodies, nq: int) -> ca.Function:
    q, dq, ddq = (ca.SX.sym(k, nq) for k in ("q", "dq", "ddq"))
    carried = [None, None] + [
        (b.spatial_inertia, np.array(b.com_m), b.weight_N, np.array(b.buoyancy_offset_m), b.buoyancy_N) for b in bodies
    ]
    return ca.Function("general", [q, dq, ddq], [rnea_tau(_joints("planar", dh, q), carried, dq, ddq)])


def _level_chains():
    for name in ("paper_fish", "fish_4link", "srl_tendon_fish"):
        yield name, load_model(name)
    for n in (1, 3, 6):
        yield f"level chain {n}", chain_model(n, "planar", seed=40 + n, spatial_dh=False)


@pytest.mark.parametrize("water", [True, False])
@pytest.mark.parametrize(("name", "model"), list(_level_chains()))
def test_planar_passes_equal_the_general_ones(name: str, model, water: bool) -> None:
    dh, bodies = model_chain(model, water)
    if name.startswith("level"):  # a θ0 offset and a joint on the previous one's origin (a = 0)
        dh = [(0.3, d, 0.0 if k == 1 else a, alpha) for k, (_, d, a, alpha) in enumerate(dh)]
    assert is_level_planar("planar", dh)
    nq = 3 + len(dh)
    ref, ours = _general(dh, bodies, nq), rnea_chain("planar", dh, bodies)
    assert ours.n_instructions() < ref.n_instructions()
    rng = np.random.default_rng(7)
    for _ in range(30):
        x = rng.uniform(-3.0, 3.0, (3, nq))
        a, b = np.array(ours(*x)), np.array(ref(*x))
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b)), name


def test_a_tilted_axis_keeps_the_general_passes() -> None:
    model = chain_model(3, "planar", seed=44, spatial_dh=False)
    dh, bodies = model_chain(model, True)
    tilted = [dh[0], (*dh[1][:3], 0.2), dh[2]]
    assert not is_level_planar("planar", tilted) and not is_level_planar("6dof", dh)
    q, dq, ddq = (ca.SX.sym(k, 6) for k in ("q", "dq", "ddq"))
    general = _general(tilted, bodies, 6)
    rng = np.random.default_rng(8)
    x = rng.uniform(-3.0, 3.0, (3, 6))
    np.testing.assert_allclose(np.array(rnea_chain("planar", tilted, bodies)(*x)), np.array(general(*x)), rtol=1e-15)
    level = ca.Function("level", [q, dq, ddq], [planar_tau(tilted, [b.spatial_inertia for b in bodies], q, dq, ddq)])
    assert np.max(np.abs(np.array(level(*x)) - np.array(general(*x)))) > 1e-6  # the tilt matters
