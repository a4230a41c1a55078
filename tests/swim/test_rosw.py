"""The Rosenbrock-W step (issue 22 item 3): its method, its structured solve, its accuracy.

ROS34PW2 is a W-method: order 3 whatever ``W`` is (checked against ``scipy.linalg.expm``
on random linear systems), L-stable when ``W`` is the Jacobian. The compiled step's
eliminated stage solve equals the dense textbook form; its step is the largest whose pilot
swim (from rest, against a quarter of the step) is accurate (``pilot.rosw_pilot_error``).
On the bundled fish it swims within 1 % of RK4's distance and 2 % of its servo work under
the sweep's 10 ms bound (issue 22's floor), and so do six seeded random fish that choose it
against RK4 at a small step (seed 9's fish, 5.6 % off at 10 ms, takes 4.8 ms).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.pilot import rosw_pilot_error
from symfish.swim.rosw import (
    ALPHA,
    GAMMA,
    GAMMAS,
    B,
    build_rosw_step,
    rosw_amplification,
    rosw_pilot_step,
    servo_jacobian,
)
from symfish.swim.simulate import simulate
from symfish.swim.step_choice import _jacobian, choose_step
from tests.helpers.fishgen import random_fish


def _linear(seed: int, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(n, n)) - 3 * np.eye(n)
    return J, rng.normal(size=(n, n))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("w", ["zero", "random", "exact"])
def test_order_3_for_any_W(seed, w):
    """Local error ∝ h⁴ (global h³): halving h divides ‖R(h) − e^{hJ}‖ by ≈ 16."""
    J, Wr = _linear(seed)
    W = {"zero": 0 * J, "random": Wr, "exact": J}[w]
    err = [np.abs(rosw_amplification(J, W, h) - expm(h * J)).max() for h in (0.02, 0.01)]
    assert err[0] / err[1] > 12


def test_L_stable_and_stiffly_accurate():
    """W exact: a stiff mode's amplification R(hλ) vanishes as 1/|hλ| (L-stable; 3/|hλ| here),
    a slow one's is e^{hλ} to the method's order."""
    J = -np.diag([1e8, 1e6, 1e4, 1.0])
    R = np.diag(rosw_amplification(J, J, 0.01))
    assert np.all(np.abs(R[:3]) * np.array([1e6, 1e4, 1e2]) < 3.0)
    assert R[3] == pytest.approx(np.exp(-0.01), rel=1e-8)
    assert sum(B) == pytest.approx(1.0, abs=1e-14)
    assert [a + g for a, g in zip(ALPHA[3], GAMMAS[3], strict=True)] + [GAMMA] == pytest.approx(B, abs=1e-14)


def _on_gait(model: str):
    fish = build_fish(model, "lh-quadratic", mode="torque")
    p = fish.system.params(wave_params(fish.model, SwimWave("lh-quadratic", tail_amplitude_L=0.1)))
    x = np.asarray(fish.system.functions["probe"](2.3, np.zeros(3), 0.2, p)).ravel()
    return fish.system, p, x


def test_compiled_step_is_the_dense_textbook_step():
    """The step's eliminated, LDLᵀ-solved stages equal (I − hγW) k = h f + h W Σγk solved densely."""
    system, p, x = _on_gait("fish_4link")
    h = 0.01
    W = servo_jacobian(system, x, p)
    A = np.linalg.inv(np.eye(len(x)) - h * GAMMA * W)
    f = system.functions["rhs"]
    ks: list[np.ndarray] = []
    for i in range(4):
        xi = x + sum((a * k for a, k in zip(ALPHA[i], ks, strict=True)), np.zeros_like(x))
        g = sum((c * k for c, k in zip(GAMMAS[i], ks, strict=True)), np.zeros_like(x))
        ks.append(A @ (h * np.asarray(f(xi, p)).ravel() + h * W @ g))
    dense = x + sum(b * k for b, k in zip(B, ks, strict=True))
    step = np.asarray(build_rosw_step(system, h)(x, p)).ravel()[:-1]
    assert np.abs(step - dense).max() <= 1e-10 * np.abs(dense).max()


def test_pilot_step_is_the_compiled_step():
    """The pilot's step, ``h`` an input, is the swim's step with ``h`` a constant (to rounding)."""
    system, p, x = _on_gait("fish_4link")
    for h in (0.01, 1 / 120):
        a = np.asarray(build_rosw_step(system, h)(x, p)).ravel()
        b = np.asarray(rosw_pilot_step(system)(x, p, h)).ravel()
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()


def test_W_is_the_servo_part_of_the_jacobian():
    """On a tracking (unsaturated) state the time column — the gait's pull through the servo,
    the only explicit time dependence — is exactly the Jacobian's; the joint-speed block is
    the stiff part: what is left has eigenvalues below a tenth of the stiffest."""
    system, p, x = _on_gait("fish_4link")
    J, W = np.asarray(_jacobian(system)(x, p)), servo_jacobian(system, x, p)
    assert np.allclose(W[:, 0], J[:, 0], rtol=1e-9, atol=1e-9 * np.abs(J[:, 0]).max())
    assert np.abs(np.linalg.eigvals(J - W)).max() < 0.1 * np.abs(np.linalg.eigvals(J)).max()


def _swim_pair(model, w, bound: float, ref_dt: float, duration: float = 10.0):
    a = simulate(model, w, duration, dt_s=bound, output_dt_s=0.1, compiled=False)
    b = simulate(model, w, duration, dt_s=ref_dt, output_dt_s=0.1, compiled=False, method="rk4")
    da, db = a.com[-1] - a.com[0], b.com[-1] - b.com[0]
    return a, np.hypot(*(da - db)), np.hypot(*db), a.servo_work[-1] / b.servo_work[-1] - 1


@pytest.mark.parametrize(("model", "step"), [("paper_fish", 0.01), ("fish_4link", 0.1 / 12)])
def test_accuracy_against_rk4(model, step):
    """The accuracy table (benchmarks/README.md) on two bundled fish: the sweep's 10 ms bound,
    ROS34PW2 chosen (fish_4link's pilot is 0.7 % off at 10 ms: 8.3 ms), against RK4 at 1 ms —
    distance within 1 %, servo work within 2 %."""
    fish = build_fish(model, mode="torque")
    w = wave_params(fish.model, SwimWave(tail_amplitude_L=0.1))
    a, err, dist, work = _swim_pair(fish.system, w, 0.01, 1e-3)
    assert a.meta["method"] == "rosw" and a.meta["dt_s"] == pytest.approx(step)
    assert err <= 0.01 * dist and abs(work) <= 0.02


@pytest.mark.parametrize("model", ["paper_fish", "fish_4link", "four_joint"])
def test_rk4_where_the_bound_sets_its_step(model):
    """At the 1 ms default RK4 is stable on every bundled fish: the swims (and goldens) keep it."""
    from pathlib import Path

    name = str(Path(__file__).parent.parent / "data" / "four_joint_fish.toml") if model == "four_joint" else model
    fish = build_fish(name, mode="torque")
    p = fish.system.params(wave_params(fish.model, SwimWave(tail_amplitude_L=0.1)))
    assert choose_step(fish.system, p, 1e-3, 0.01).method == "rk4"


def _seeded_fish(seed: int):
    """A random planar fish of 2–4 joints drawn by a seeded NumPy generator (not Hypothesis, whose
    draws also depend on the constants of the modules imported before the test: the fish it found
    depended on the order the tests ran in)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 5))

    def draw(lo: float, hi: float) -> list[float]:
        return [float(v) for v in rng.uniform(lo, hi, n + 1)]

    return random_fish(draw(0.05, 1.5), draw(0.05, 0.3), draw(0.02, 0.15))


#: the first six seeds from 0 whose fish choose ROS34PW2 under the 10 ms bound (seeds 0, 1, 4 and 6
#: choose RK4). Seed 9's fish (3 joints, |λ|max 525 1/s) swam 5.6 % off RK4's distance at 10 ms
#: (its heading drifts; it swims 6.5 cm in 5 s): its pilot rejects the 10 ms step (the next test)
ROSW_SEEDS = [2, 3, 5, 7, 8, 9]


def test_pilot_rejects_the_bound_where_it_is_inaccurate():
    """Seed 9's pilot at the 10 ms bound is off by several tolerances; the chosen step's is within
    one, and the chosen step is smaller than the bound (the seeds' test then checks the swim)."""
    fish = build_fish(_seeded_fish(9), mode="torque")
    p = fish.system.params(wave_params(fish.model, SwimWave(tail_amplitude_L=0.1)))
    c = choose_step(fish.system, p, 0.01, 0.1, 1e-3)
    assert c.method == "rosw" and c.dt_s < 0.01
    assert rosw_pilot_error(fish.system, p, 0.01, 0.1) > 2 and rosw_pilot_error(fish.system, p, c.dt_s, 0.1) <= 1


@pytest.mark.parametrize("seed", ROSW_SEEDS)
def test_random_fish_rosw_against_rk4(seed):
    """Random fish that choose ROS34PW2 under the 10 ms bound swim 5 s within 1 % (+0.1 mm) of
    RK4's distance at a small step (≤ 0.5/|λ|max) and within 2 % of its servo work."""
    fish = build_fish(_seeded_fish(seed), mode="torque")
    w = wave_params(fish.model, SwimWave(tail_amplitude_L=0.1))
    c = choose_step(fish.system, fish.system.params(w), 0.01, 0.1, 1e-3)
    assert c.method == "rosw" and c.stiffness_per_s < 4000
    _a, err, dist, work = _swim_pair(fish.system, w, 0.01, min(1e-3, 0.5 / c.stiffness_per_s), 5.0)
    assert err <= 0.01 * dist + 1e-4 and abs(work) <= 0.02
