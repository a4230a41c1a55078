"""Property: any valid planar fish swims 10 s with any family at default settings, converged.

Random models of 2–6 joints, link masses 0.01–2 kg, lengths 0.02–0.3 m,
spans 0.01–0.2 m (each link drawn on its own), a wave family drawn from all
registered ones, the default gait (1.1 Hz, λ = 0.95 L, tail amplitude 0.1 L),
servo-driven: the swim must not diverge, and a run with half the step (RK4)
or half the step bound (CVODES) must end within 1 % of the same displacement
(plus 0.1 mm for fish that hardly move). Swims run interpreted
(``compiled=False``): no C compiler per drawn model. ``max_examples`` keeps
the test to ~half a minute on a loaded 2-core machine; ``benchmarks/bench_swim.py
--property N`` runs the same check on N models × every family.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import simulate
from symfish.waves import families, get_family
from tests.helpers.fishgen import random_fish

#: The registered planar wave families (not the gain-scaled copies swims register as they
#: go, nor the 3-D families, which these yaw-only fish refuse).
FAMILIES = tuple(f for f in families() if "*" not in f and not get_family(f).is_3d)


@st.composite
def fish_and_family(draw):
    n = draw(st.integers(2, 6))
    links = n + 1
    masses = draw(st.lists(st.floats(0.01, 2.0), min_size=links, max_size=links))
    lengths = draw(st.lists(st.floats(0.02, 0.3), min_size=links, max_size=links))
    spans = draw(st.lists(st.floats(0.01, 0.2), min_size=links, max_size=links))
    return random_fish(masses, lengths, spans), draw(st.sampled_from(FAMILIES))


def converged_swim(model, family: str) -> tuple[float, float, str]:
    """(|Δa − Δb| (m), |Δb| (m), method): end displacements of a default 10 s swim and of its
    half-step run."""
    fish = build_fish(model, family, mode="torque")
    p = wave_params(fish.model, SwimWave(family, tail_amplitude_L=0.1))
    a = simulate(fish.system, p, 10.0, compiled=False)
    b = simulate(fish.system, p, 10.0, dt_s=a.meta["dt_s"] / 2, compiled=False)
    da, db = a.com[-1] - a.com[0], b.com[-1] - b.com[0]
    return float(np.hypot(*(da - db))), float(np.hypot(*db)), a.meta["method"]


@settings(
    max_examples=4,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(fish_and_family())
def test_random_fish_swim_converged(case):
    model, family = case
    err, dist, _ = converged_swim(model, family)
    assert err <= 0.01 * dist + 1e-4
