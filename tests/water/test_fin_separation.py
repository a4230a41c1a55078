"""``fin_separation`` against the slender wing it modifies (Jones 1946) and the separated plate (Kirchhoff).

A straight fish (q = 0) translating at forward U with lateral W has the tail tip's
trailing-edge force ``F_te = (½ m W², −m U W)`` (Lighthill: the axial part is the
slender wing's leading-edge suction, half of ``C_L α``). The term removes the
fraction σ of that suction and nothing else: at σ = 1 the force is normal to the
fin, the separated plate's. Over a beat of a small-amplitude travelling wave the
remaining mean thrust is ``½ m a² U k (ω − U k)`` against Lighthill's
``¼ m a² (ω² − U² k²)``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.model import load_model
from symfish.water.hydro import HydroOptions, build_hydro_terms, trailing_edge_mass
from symfish.water.records import coefficient_names, default_coefficients, with_coefficients, with_terms

OPTS = HydroOptions(eps_m_s=1e-9)


@pytest.fixture(scope="module")
def fish():
    model = with_terms(load_model("paper_fish"), ("fin_separation",))
    return model, build_dynamics(model)


def _forces(model, dyn, U: float, W: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    f = build_hydro_terms(model, dyn, OPTS)
    dq = np.zeros(dyn.n_q)
    dq[0], dq[1] = U, W
    out = dict(zip(f.name_out(), f(np.zeros(dyn.n_q), dq), strict=True))
    return tuple(np.asarray(out[k]).ravel() for k in ("F_te", "Q_te", "Q_fin_separation", "Q_drag"))


@pytest.mark.parametrize("sigma", [0.0, 0.3, 1.0])
def test_separation_removes_that_fraction_of_the_suction_only(fish, sigma: float) -> None:
    model, dyn = fish
    model = with_coefficients(model, {"separation": sigma})
    U, W = 0.2, 0.35
    F_te, Q_te, Q_sep, _ = _forces(model, dyn, U, W)
    m = trailing_edge_mass(model)
    np.testing.assert_allclose(F_te[:2], [0.5 * m * W**2, -m * U * W], rtol=1e-9)  # Lighthill's, unchanged
    # straight fish: the tip force acts on the base's x as itself; the suction is along x only
    assert Q_sep[0] == pytest.approx(-sigma * 0.5 * m * W**2, rel=1e-9, abs=1e-15)
    assert Q_sep[1] == pytest.approx(0.0, abs=1e-12)
    total_x = Q_te[0] + Q_sep[0]
    assert total_x == pytest.approx((1 - sigma) * 0.5 * m * W**2, rel=1e-9, abs=1e-12)
    if sigma == 1.0:  # the separated plate: no force along the fin
        assert abs(total_x) <= 1e-12 * abs(Q_te[1])


def test_the_default_and_the_record() -> None:
    model = with_terms(load_model("srl_tendon_fish"), ("fin_separation",))
    names = coefficient_names(model)
    assert names[-1] == "separation" and default_coefficients(model)[-1] == 0.5
    plain = with_terms(load_model("srl_tendon_fish"), ())
    assert coefficient_names(plain) == names[:4]


def test_beat_mean_thrust_is_lighthills_times_the_slip_factor(fish) -> None:
    """A tip moving as the tail of ``h = a cos(kx − ωt)`` at forward U: lateral ``W = h_t``, slope ``h_x``.

    The period means of the tip force's forward component (the fin's normal ``(−h_x, 1)``, so
    ``F_τ − h_x F_n`` to first order in the slope) are Lighthill's ``¼ m a² (ω² − U²k²)`` without the term and
    ``½ m a² U k (ω − Uk)`` with σ = 1 (module docstring), to second order in a.
    """
    model, dyn = fish
    a, k, omega, U = 1e-3, 2 * math.pi / 0.4, 2 * math.pi * 1.5, 0.25
    t = np.linspace(0.0, 2 * math.pi / omega, 400, endpoint=False)
    results = {}
    for sigma in (0.0, 1.0):
        mod = with_coefficients(model, {"separation": sigma})
        m = trailing_edge_mass(mod)
        thrust = []
        for ti in t:
            # h = a cos(kξ + ωt), ξ headward from the tip: the wave runs tailward while the fish swims at U
            ht, hx = -a * omega * math.sin(omega * ti), -a * k * math.sin(omega * ti)
            # in the fin's frame: forward speed U, normal speed w_n = h_t − U h_x (Lighthill's w)
            F_te, _, Q_sep, _ = _forces(mod, dyn, U, ht - U * hx)
            F = F_te[:2] + np.array([Q_sep[0], Q_sep[1]])
            thrust.append(F[0] - hx * F[1])  # F_y on the fin tilted by h_x: its forward share
        results[sigma] = (float(np.mean(thrust)), m)
    mean0, m = results[0.0]
    mean1, _ = results[1.0]
    assert mean0 == pytest.approx(0.25 * m * a**2 * (omega**2 - U**2 * k**2), rel=1e-6)
    assert mean1 == pytest.approx(0.5 * m * a**2 * U * k * (omega - U * k), rel=1e-6)
    V = omega / k
    assert mean1 / mean0 == pytest.approx(2 * (U / V) / (1 + U / V), rel=1e-6)


def test_a_model_naming_none_swims_as_before(fish) -> None:
    model, dyn = fish
    plain = load_model("paper_fish")
    f0, f1 = (
        build_hydro_terms(plain, dyn, OPTS),
        build_hydro_terms(with_coefficients(model, {"separation": 0.0}), dyn, OPTS),
    )
    rng = np.random.default_rng(3)
    q, dq = rng.normal(size=dyn.n_q) * 0.3, rng.normal(size=dyn.n_q)
    a, b = f0(q, dq), f1(q, dq)
    for x, y in zip(a[:5], b[:5], strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    assert dataclasses.replace(model.water, terms=()).terms == plain.water.terms
