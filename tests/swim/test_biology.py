"""Validation against fish biology (SPEC §8), with the physics' own numbers stated.

Measured here (paper fish, Lighthill-quadratic gait at a 0.1 L tail
amplitude, λ = 0.95 L): U/f ≈ 0.49 L per beat, St ≈ 0.28, simulated Froude
efficiency ≈ 0.52 against 0.50 from the chain's intended kinematics. The
continuous-wave estimate (1 + U/c)/2 ≈ 0.76 is *not* reproduced: a 3-link
chain's rigid tail link does not follow the wave's slope at the tail, and
eq 5 is sensitive to that slope (see the notebook and the closing note).
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.swim import metrics as M
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import simulate


def _steady(r, f, window_s=8.0):
    T = 1.0 / f
    n = int(window_s / T)
    return r.t >= r.t[-1] - n * T - 1e-9  # whole periods at the end of the swim


@pytest.fixture(scope="module")
def servo_fish():
    return build_fish("paper_fish", "lh-quadratic", mode="torque")


@pytest.fixture(scope="module")
def swims(servo_fish):
    out = {}
    for f in (0.4, 0.6, 0.8, 1.0, 1.2):
        p = wave_params(servo_fish.model, SwimWave("lh-quadratic", f_hz=f, tail_amplitude_L=0.1))
        out[f] = simulate(servo_fish.system, p, 20.0, dt_s=5e-3, output_dt_s=0.005)
    return out


def test_speed_grows_linearly_with_frequency(swims):
    f = np.array(sorted(swims))
    U = np.array([M.mean_speed(swims[x].t[_steady(swims[x], x)], swims[x].com[_steady(swims[x], x)]) for x in f])
    a, b = np.polyfit(f, U, 1)
    r2 = 1 - np.sum((U - (a * f + b)) ** 2) / np.sum((U - U.mean()) ** 2)
    assert r2 >= 0.99
    stride = U / f / 0.45
    assert np.ptp(stride) < 0.05  # nearly constant stride length (body lengths per beat)


def test_strouhal_in_the_efficient_band(swims):
    for f, r in swims.items():
        sel = _steady(r, f)
        U = M.mean_speed(r.t[sel], r.com[sel])
        st = M.strouhal(f, M.tail_excursion(r.tip[sel], r.com[sel]), U)
        assert 0.2 <= st <= 0.4, (f, st)


def test_froude_efficiency_matches_lighthill_on_the_same_kinematics(swims, servo_fish):
    f = 1.0
    r = swims[f]
    sel = _steady(r, f)
    t = r.t[sel][:-1]
    U = M.mean_speed(r.t[sel], r.com[sel])
    psi = r.q[:, 2:].sum(axis=1)
    axis = np.c_[np.cos(psi), np.sin(psi)][sel][:-1]
    eta_sim = M.froude_efficiency(t, r.tip[sel][:-1], axis, r.com[sel][:-1])
    lengths = [-j.a_m for j in servo_fish.model.joints]
    eta_chain = M.chain_froude_efficiency(t, r.q[sel][:-1, 3:], lengths, U)
    assert eta_sim == pytest.approx(eta_chain, abs=0.05)
    assert 0.3 < eta_sim < 1.0
