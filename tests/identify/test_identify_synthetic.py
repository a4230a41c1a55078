"""Identifiability on synthetic data: swim a model with known coefficients, track its head with
1–2 mm noise and dropped frames, fit, and recover the coefficients (or warn when they cannot be told apart)."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.identify.fit import fit_statistics, identify, predict
from symfish.identify.track import run_case
from symfish.water.hydro import default_coefficients
from tests.helpers.identify import TRUE, synthetic_case


@pytest.fixture(scope="module")
def cases(paper_replay, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("synthetic")
    return [
        synthetic_case(paper_replay, tmp, "slow", 0.9, 0.0015, 1, 3),
        synthetic_case(paper_replay, tmp, "fast", 1.6, 0.0015, 2, 3),
    ]


def test_one_coefficient_is_recovered_within_2_percent(paper_replay, cases):
    start = TRUE.copy()
    start[2] = 0.02  # friction starts at the typical value, the others are known
    fit = identify(paper_replay, cases, fit=("friction",), start=start)
    assert fit.values[0] == pytest.approx(TRUE[2], rel=0.02)
    assert not fit.warnings
    assert fit.rollouts >= 2 and fit.jacobians >= 1
    assert all(rms < 0.003 for rms in fit.residual_rms_m.values())  # residual at the noise level


def test_indistinguishable_pair_is_within_2_sigma_and_warned(paper_replay, cases):
    """Friction and the trailing-edge scale both only set the speed level of a straight swim."""
    start = TRUE.copy()
    start[[2, 3]] = [0.02, 1.0]
    fit = identify(paper_replay, cases, fit=("friction", "trailing_edge"), start=start)
    assert np.all(np.abs(fit.values - TRUE[[2, 3]]) <= 2 * fit.std_errors), (fit.values, fit.std_errors)
    assert any("friction and trailing_edge are indistinguishable" in w for w in fit.warnings)
    assert abs(fit.correlation[0, 1]) > 0.98


def test_exact_jacobian_matches_finite_differences(paper_replay, cases):
    """The sensitivity-propagated Jacobian is that of the discrete swim (central differences agree)."""
    c = default_coefficients(paper_replay.model)
    run = run_case(paper_replay, cases[0], c)
    v0 = cases[0].x0[4:7]
    for j in (1, 4):  # drag, and the start velocity Ẋ
        h = 1e-6
        z = np.concatenate([c, v0])
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        rp = run_case(paper_replay, cases[0], zp[:4], False, zp[4:]).r
        rm = run_case(paper_replay, cases[0], zm[:4], False, zm[4:]).r
        fd = (rp - rm) / (2 * h)
        assert np.allclose(run.J[:, j], fd, rtol=1e-4, atol=1e-7 * max(1.0, np.abs(fd).max()))


def test_rank_deficiency_warning_fires_on_identical_columns():
    J = np.array([[1.0, 2.0], [2.0, 4.0000001], [3.0, 6.0]])
    _, corr, cond, warnings = fit_statistics(J, np.array([0.1, -0.1, 0.05]), ["drag", "friction"])
    assert cond > 1e6 and any("drag and friction" in w for w in warnings)
    _, _, cond2, warnings2 = fit_statistics(np.eye(3)[:, :2], np.zeros(3), ["drag", "friction"])
    assert cond2 == pytest.approx(1.0) and not warnings2


def test_predict_reports_the_measured_protocol(paper_replay, cases):
    preds = predict(paper_replay, cases, TRUE)
    for p in preds:  # the true water predicts its own recordings' speed (noise aside)
        assert abs(p.error_pct) < 2.0


def test_a_trial_step_whose_replay_diverges_is_rejected_not_fatal(paper_replay, cases, monkeypatch):
    """A coefficient set the swim cannot follow (here: the first trial step, made to diverge) is a
    rejected step: the trust region shrinks, the fit still recovers the friction and says it rejected one."""
    import symfish.identify.objective as objective_module
    from symfish.infra.errors import SimulationError

    real = objective_module.run_case
    tripped = []

    def fragile(replay, case, c, **kw):  # noqa: ANN001, ANN202
        if c[2] != 0.02 and not tripped:
            tripped.append(c[2])
            raise SimulationError("the replay diverged (test)")
        return real(replay, case, c, **kw)

    monkeypatch.setattr(objective_module, "run_case", fragile)
    start = TRUE.copy()
    start[2] = 0.02
    fit = identify(paper_replay, cases, fit=("friction",), start=start)
    assert tripped, "no trial step: the test did not exercise the rejection"
    assert fit.values[0] == pytest.approx(TRUE[2], rel=0.02)
    assert any("1 trial step(s) made a replay diverge" in w for w in fit.warnings)


def test_speed_band_gradient_matches_finite_differences_of_the_predicted_speed(paper_replay, cases):
    """∂U/∂c from the replay's exact Jacobian equals central differences of the predicted speed."""
    from symfish.identify.track import predicted_speed
    from symfish.identify.uncertainty import speed_gradient

    case, h = cases[1], 1e-6
    run = run_case(paper_replay, case, TRUE)
    g = speed_gradient(case.recording.t, run.J[: case.recording.n_frames, :4])
    for j in range(4):
        cp, cm = TRUE.copy(), TRUE.copy()
        cp[j] += h
        cm[j] -= h
        fd = [
            predicted_speed(paper_replay, case, run_case(paper_replay, case, c, with_jacobian=False).poses)
            for c in (cp, cm)
        ]
        assert g[j] == pytest.approx((fd[0] - fd[1]) / (2 * h), rel=1e-4, abs=1e-9)


def test_a_fit_carries_an_inflated_covariance_and_predict_its_bands(paper_replay, cases):
    from symfish.identify.uncertainty import Z95

    fit = identify(paper_replay, cases, ["friction"])
    assert fit.covariance.shape == (1, 1) and fit.inflation >= 1.0
    # the inflated variance is τ × the independent-frames one (whose root is the standard error)
    assert fit.covariance[0, 0] == pytest.approx(fit.inflation * fit.std_errors[0] ** 2, rel=1e-9)
    plain = predict(paper_replay, cases, fit.coefficients)
    banded = predict(paper_replay, cases, fit.coefficients, fit.covariance, fit.names)
    for p, b in zip(plain, banded, strict=True):
        assert p.predicted_speed_low_m_s is None and b.predicted_speed_m_s == p.predicted_speed_m_s
        assert b.predicted_speed_low_m_s < b.predicted_speed_m_s < b.predicted_speed_high_m_s
        half = (b.predicted_speed_high_m_s - b.predicted_speed_low_m_s) / 2
        assert half / Z95 < 0.05 * b.predicted_speed_m_s


def test_a_fit_dogbox_leaves_unconverged_is_finished_by_trf_within_the_cap(paper_replay, cases, monkeypatch):
    """The solver's second stage: with the first (dogbox) allowed a single evaluation it stops capped;
    trf continues from there, recovers the friction and says it converged, all within the one cap."""
    import symfish.identify.fit as fit_module

    monkeypatch.setattr(fit_module, "STAGES", (("dogbox", 1, "jac"), ("trf", None, 1.0)))
    start = TRUE.copy()
    start[2] = 0.02
    fit = identify(paper_replay, cases, fit=("friction",), start=start, max_evaluations=40)
    assert fit.status.startswith("converged (trf)"), fit.status
    assert fit.values[0] == pytest.approx(TRUE[2], rel=0.02)
    assert 2 <= len(fit.history) <= 40


def test_a_fit_dogbox_converges_needs_no_second_stage(paper_replay, cases):
    start = TRUE.copy()
    start[2] = 0.02
    fit = identify(paper_replay, cases, fit=("friction",), start=start)
    assert fit.status.startswith("converged (dogbox)"), fit.status
