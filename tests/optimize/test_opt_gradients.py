"""Exact derivatives: CasADi AD of the NLP's objective and constraints against central finite differences.

The AD Jacobians are built from ``problem.nlp`` (what IPOPT differentiates);
the finite differences use the numeric ``problem.functions`` (what the
report and the benchmark evaluate), so the test also proves both describe the
same NLP. Step ``H = 1e-6`` in scaled variables (all O(1)); central
differences then carry a truncation error ~H² and a round-off ~1e-16·|g|/H.
Tolerance: every column agrees to ``RTOL`` of that column's largest entry
(plus ``ATOL``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from symfish.optimize import start_points

H = 1e-6
RTOL, ATOL = 1e-5, 1e-8


@pytest.fixture(scope="module")
def jacobians(problem):
    x, p = problem.nlp["x"], problem.nlp["p"]
    return ca.Function(
        "nlp_jacobians",
        [x, p],
        [problem.nlp["f"], ca.jacobian(problem.nlp["f"], x), ca.jacobian(problem.nlp["g"], x)],
        ["z", "p"],
        ["f", "df_dz", "dg_dz"],
    )


def _central(fn, z, p) -> np.ndarray:
    cols = []
    for i in range(z.size):
        e = np.zeros(z.size)
        e[i] = H
        cols.append((np.array(fn(z + e, p)).ravel() - np.array(fn(z - e, p)).ravel()) / (2 * H))
    return np.array(cols).T


def _points(problem):
    return {"initial guess": problem.initial(), "latin-hypercube start": start_points(problem, 2, seed=3)[1]}


def _assert_close(ad: np.ndarray, fd: np.ndarray) -> None:
    scale = np.max(np.abs(ad), axis=0)
    err = np.abs(ad - fd)
    assert np.all(err <= RTOL * scale + ATOL), (err / (scale + ATOL)).max(axis=0)


@pytest.mark.parametrize("where", ["initial guess", "latin-hypercube start"])
def test_objective_gradient(problem, jacobians, where):
    z, p = _points(problem)[where], problem.parameters()
    f, df, _ = jacobians(z, p)
    assert float(f) == pytest.approx(float(problem.functions["objective"](z, p)[0]), rel=1e-12)
    fd = _central(lambda z, p: problem.functions["objective"](z, p)[0], z, p)
    _assert_close(np.array(df), fd)
    assert np.abs(np.array(df)).max() > 1e-3  # not a trivially flat objective


@pytest.mark.parametrize("where", ["initial guess", "latin-hypercube start"])
def test_constraint_jacobian(problem, jacobians, where):
    z, p = _points(problem)[where], problem.parameters()
    dg = np.array(jacobians(z, p)[2])
    assert dg.shape == (problem.lbg.size, z.size)
    _assert_close(dg, _central(problem.functions["constraints"], z, p))


def test_gradient_with_respect_to_another_start_heading(problem, jacobians):
    """The parametric NLP: derivatives also hold for p ≠ the scenario's start."""
    z, p = problem.initial(), problem.parameters(heading_rad=0.3)
    fd = _central(lambda z, p: problem.functions["objective"](z, p)[0], z, p)
    _assert_close(np.array(jacobians(z, p)[1]), fd)


def test_objective_is_differentiable_where_a_step_lands_on_the_ramp_end(problem, jacobians):
    """Regression: with T = 6.4 s RK4 step 5 (t = 5·T/64) lands exactly on the end of the 0.5 s start-up ramp.

    With the former quintic ramp the joint accelerations had a kink there and the
    one-sided slopes in the swim duration differed by ~4 % (AD returned their
    mean); the C³ ramp keeps them equal. T = tail_beats / f = 7.04 / 1.1.
    """
    z, p = problem.initial(), problem.parameters()
    fn = problem.functions["objective"]
    i = problem.names.index("tail_beats")
    z[i] = 7.04 / problem.scale[i]
    assert problem.values(z)["f"] == 1.1 and problem.n_steps == 64
    assert float(fn(z, p)[3]) == pytest.approx(6.4, rel=1e-12)  # the duration output
    e = np.zeros(z.size)
    e[i] = 1e-5
    forward = (float(fn(z + e, p)[0]) - float(fn(z, p)[0])) / 1e-5
    backward = (float(fn(z, p)[0]) - float(fn(z - e, p)[0])) / 1e-5
    assert forward == pytest.approx(backward, rel=1e-3)
    assert float(np.array(jacobians(z, p)[1]).ravel()[i]) == pytest.approx((forward + backward) / 2, rel=1e-4)
