"""Least-squares identification of the hydrodynamic coefficients from recordings, and predictions.

:func:`identify` minimises ``½ Σ_recordings |r(c)|²`` (:mod:`symfish.identify.track`)
over the coefficients named in ``fit`` (the others stay at the model's
values) with SciPy's bounded least squares and the exact Jacobian of the
replayed swim, in two stages (:data:`STAGES`): ``dogbox`` (a trust-region
Gauss–Newton method whose active set pins a coefficient the data push
against a physical bound — with the laminar law, head form drag and Lamb's
head added mass it converges in ~15 evaluations where the interior-point
``trf`` takes ~55, measured) for 20 evaluations; if it has not converged by
then, ``trf``
(reflective trust region, unit ``x_scale``: the coefficients are O(1)
multiples of their physical references, the start velocities m/s) from where
it stopped, for the rest. Dogbox alone crawls when several coefficients sit
on bounds at once and a direction is flat (srl_tendon_fish with
``fin_added_mass`` + ``fin_separation``: added mass, drag and the separated
fraction on bounds, friction trading against form drag — 300 evaluations
without converging, cost still falling 0.5 % per step; ``trf`` from the same
start converges in 79, and from three starts to the same place, the flat pair
apart; 20 of dogbox then trf converge in 110, to a 2 % lower cost. With
dogbox's share a quarter of the cap, as before, where the fit ended depended
on the cap: 75 of dogbox then trf took 191 to trf's point, 63 took 147 to the
lower one, measured on f1_00 + f1_75).
It stops when it has **converged**: when the full
Gauss–Newton step from the current point would move every parameter by less
than ``STEP_TOL_SIGMA`` (0.1) of its standard error — a change the data cannot
tell from noise — not at the evaluation cap (which remains as a guard; the
status says which).
Uncertainty from the Jacobian at the optimum: ``cov = σ² (JᵀJ)⁻¹``,
``σ² = |r|² / (m − p)``; the standard errors treat the frame residuals as
independent, which they are not (they are smooth in time), so they are a
lower bound; :attr:`Fit.covariance` is that covariance inflated by the
residuals' autocorrelation time (:mod:`symfish.identify.uncertainty`), the one
prediction bands use. Rank deficiency: when the column-scaled Jacobian's condition
number exceeds ``1e6`` or two coefficients correlate beyond ±0.98, a warning
names the pair (e.g. drag and friction indistinguishable on the data).
A trial step whose replay diverges (a coefficient set the swim cannot follow)
is rejected: its residuals are infinite, which SciPy's trust-region methods
never accept (they shrink the region and try again); a warning counts them
(the objective, its replays and counts: :mod:`symfish.identify.objective`).
The solver's linear algebra (the ~1 200 × 10 Jacobian's least squares, a few
per step) runs on one BLAS thread (``threadpoolctl``): OpenBLAS's threads cost
more than they give at that size and, spinning, slow the rollouts too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from symfish.identify.cases import N_START, Replay, ReplayCase
from symfish.identify.objective import Objective
from symfish.identify.results import Fit, Prediction
from symfish.identify.track import predicted_speed, run_case
from symfish.identify.uncertainty import inflated_covariance, speed_band, speed_gradient
from symfish.infra.errors import BadValue, IdentifyError
from symfish.markers.summary import track_speed
from symfish.model.fish import FishModel
from symfish.water.catalogue import CORE, LAMINAR_FRICTION
from symfish.water.records import coefficient_names, default_coefficients, record

__all__ = ["BOUNDS", "LAMINAR_FRICTION_BOUNDS", "coefficient_bounds", "identify", "predict", "fit_statistics"]

#: physical ranges of today's coefficients (lower, upper); friction's under the quadratic law (Cf) —
#: the records' (:mod:`symfish.water.catalogue`, with their sources)
BOUNDS = {s.name: (s.lo, s.hi) for s in CORE}
#: friction under the laminar law is the multiple of Blasius' flat-plate value
LAMINAR_FRICTION_BOUNDS = (LAMINAR_FRICTION.lo, LAMINAR_FRICTION.hi)


def coefficient_bounds(name: str, model: FishModel) -> tuple[float, float]:
    """(lower, upper): the physical range of coefficient ``name``'s record for ``model``."""
    return record(model, name).range


CONDITION_LIMIT = 1e6
CORRELATION_LIMIT = 0.98
#: converged when an accepted step moves every parameter by less than this fraction of its standard error
STEP_TOL_SIGMA = 0.1
#: the solver's stages (module docstring): SciPy method, its evaluations (``None``: what is left of the
#: cap), ``x_scale``
STAGES = (("dogbox", 20, "jac"), ("trf", None, 1.0))


def _check_names(fit: Sequence[str], names: Sequence[str]) -> list[int]:
    bad = [n for n in fit if n not in names]
    if bad or not fit or len(set(fit)) != len(fit):
        raise IdentifyError(
            "invalid coefficients to fit", [BadValue("fit", list(fit), f"distinct names among {tuple(names)}")]
        )
    return [list(names).index(n) for n in fit]


def fit_statistics(
    J: np.ndarray, r: np.ndarray, names: Sequence[str]
) -> tuple[np.ndarray, np.ndarray, float, list[str]]:
    """Standard errors, correlation matrix, scaled condition number and rank warnings from J and r."""
    m, p = J.shape
    scale = np.linalg.norm(J, axis=0)
    scale[scale == 0] = 1.0
    sv = np.linalg.svd(J / scale, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    sigma2 = float(r @ r) / max(1, m - p)
    cov = sigma2 * np.linalg.pinv(J.T @ J)
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    warnings = []
    if cond > CONDITION_LIMIT:
        warnings.append(f"rank-deficient fit: scaled condition number {cond:.3g} > {CONDITION_LIMIT:.0e}")
    for i in range(p):
        for j in range(i + 1, p):
            if abs(corr[i, j]) > CORRELATION_LIMIT:
                warnings.append(
                    f"{names[i]} and {names[j]} are indistinguishable on these data (correlation {corr[i, j]:+.3f})"
                )
    return se, corr, cond, warnings


def _standard_errors(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    """√diag(σ² (JᵀJ)⁺), σ² = |r|²/(m − p)."""
    m, p = J.shape
    cov = float(r @ r) / max(1, m - p) * np.linalg.pinv(J.T @ J)
    return np.sqrt(np.clip(np.diag(cov), 0, None))


def _gauss_newton_step(J: np.ndarray, r: np.ndarray, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The undamped Gauss–Newton step, parameters held at a bound they are pushed against left out."""
    g = J.T @ r
    span = hi - lo
    held = ((x - lo <= 1e-6 * span) & (g > 0)) | ((hi - x <= 1e-6 * span) & (g < 0))
    step = np.zeros_like(x)
    free = ~held
    step[free] = -np.linalg.lstsq(J[:, free], r, rcond=None)[0]
    return step


def identify(
    replay: Replay,
    cases: Sequence[ReplayCase],
    fit: Sequence[str] | None = None,
    start: np.ndarray | None = None,
    progress: Callable[[int, float], None] | None = None,
    max_evaluations: int = 300,
    step_tol_sigma: float = STEP_TOL_SIGMA,
    bounds: dict[str, tuple[float, float]] | None = None,
    workers: int | None = None,
) -> Fit:
    """Fit the coefficients ``fit`` (default: every identifiable record of the model) on ``cases``
    (module docstring), each within its record's physical range (or the ``bounds`` given for it by name:
    a diagnosis of where the data push, never a calibration); start from the model's values.
    ``workers``: recordings replayed at once, 1 or more (:func:`symfish.identify.track.side_by_side`;
    None: :data:`symfish.identify.track.MAX_WORKERS`, in turn unless changed); the fit is the same bit
    for bit.

    Each recording's start velocity (Ẋ, Ẏ, ψ̇) is fitted with them as a nuisance
    parameter (3 per recording; the standard errors are the coefficients'
    marginal ones, nuisance included).
    """
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise IdentifyError("invalid replay workers", [BadValue("workers", workers, "1 or more, or None")])
    names = coefficient_names(replay.model)
    if fit is None:
        fit = [n for n in names if record(replay.model, n).spec.identifiable]
    idx = _check_names(fit, names)
    if not cases:
        raise IdentifyError("identify needs at least one recording")
    c0 = default_coefficients(replay.model) if start is None else np.asarray(start, dtype=float)
    k = len(idx)
    box = [(bounds or {}).get(n) or coefficient_bounds(n, replay.model) for n in fit]
    lo = np.concatenate([[b[0] for b in box], np.full(N_START * len(cases), -5.0)])
    hi = np.concatenate([[b[1] for b in box], np.full(N_START * len(cases), 5.0)])
    objective = Objective(replay, cases, c0, idx, workers, progress)
    accepted: list[float] = []

    def converged(x: np.ndarray) -> None:
        """Stop once the full Gauss–Newton step would move every parameter by < step_tol_sigma σ
        and the last accepted step lowered the cost by < 1 % (far from the optimum σ, taken from
        the residual, is large too: the step test alone stopped a fit at its start, measured)."""
        r, J = objective.evaluate(x)
        accepted.append(float(r @ r))
        settled = len(accepted) > 1 and accepted[-2] - accepted[-1] < 0.01 * accepted[-1]
        if settled and np.all(np.abs(_gauss_newton_step(J, r, x, lo, hi)) <= step_tol_sigma * _standard_errors(J, r)):
            raise StopIteration

    t0 = time.perf_counter()
    theta = np.concatenate([np.clip(c0[idx], lo[:k] + 1e-9, hi[:k] - 1e-9)] + [c.x0[4:7] for c in cases])
    budget = max_evaluations
    with threadpool_limits(1, user_api="blas"):  # small dense algebra: BLAS threads only cost (docstring)
        for method, evaluations, scale in STAGES:
            n0 = len(objective.history)
            sol = least_squares(
                objective.residuals,
                theta,
                jac=objective.jacobian,
                bounds=(lo, hi),
                method=method,
                x_scale=scale,
                tr_solver="exact",
                max_nfev=max(1, budget if evaluations is None else min(budget, evaluations)),
                xtol=1e-10,
                ftol=1e-12,
                callback=converged,
            )
            budget -= len(objective.history) - n0
            theta = np.clip(sol.x, lo, hi)
            if sol.status != 0 or budget <= 0:  # converged (or scipy's own tolerance): no second stage
                break
            accepted.clear()
    if sol.status == -2:
        sol.message = f"converged ({method}): the Gauss–Newton step is < {step_tol_sigma:g} σ in every parameter"
    return _fit_at(objective, tuple(fit), sol.x, sol.message, (lo, hi), time.perf_counter() - t0)


def _fit_at(
    objective: Objective,
    fit: tuple[str, ...],
    x: np.ndarray,
    message: str,
    box: tuple[np.ndarray, np.ndarray],
    seconds: float,
) -> Fit:
    """The :class:`Fit` at the solver's point ``x``: statistics, residuals per recording, warnings."""
    cases, k, (lo, hi) = objective.cases, objective.k, box
    r, J = objective.evaluate(x)
    runs = objective.runs(x)
    names = list(fit) + [f"{v}[{i}]" for i in range(len(cases)) for v in ("vx0", "vy0", "wz0")]
    se, corr, cond, warnings = fit_statistics(J, r, names)
    warnings = [w for w in warnings if not ("[" in w.split(" and ")[0] and "[" in w.split(" and ")[-1])]
    rms = {
        case.recording.file: float(np.sqrt(np.mean(run.r[: case.recording.n_frames] ** 2)))
        for case, run in zip(cases, runs, strict=True)
    }
    at_bound = [n for n, v, a, b in zip(fit, x[:k], lo[:k], hi[:k], strict=True) if min(v - a, b - v) < 1e-3 * (b - a)]
    if at_bound:
        warnings.append("at a physical bound (the data push beyond it): " + ", ".join(at_bound))
    counts = objective.counts
    if counts["diverged"]:
        warnings.append(f"{counts['diverged']} trial step(s) made a replay diverge and were rejected")
    # the autocorrelation blocks: each recording's distance and yaw residuals (its one speed entry has none)
    blocks = [
        b for case, run in zip(cases, runs, strict=True) for b in np.split(run.r[: 2 * case.recording.n_frames], 2)
    ]
    cov, tau = inflated_covariance(J, r, blocks)
    return Fit(
        fit,
        x[:k].copy(),
        se[:k],
        corr[:k, :k],
        objective.coefficients(x),
        objective.c0,
        rms,
        cond,
        tuple(warnings),
        counts["rollouts"],
        counts["jacobians"],
        seconds,
        message,
        objective.history,
        start_velocities=[objective.start_velocity(x, i).copy() for i in range(len(cases))],
        covariance=cov[:k, :k],
        inflation=tau,
        poses=[run.poses for run in runs],
    )


def predict(
    replay: Replay,
    cases: Sequence[ReplayCase],
    coefficients: np.ndarray,
    covariance: np.ndarray | None = None,
    fitted: Sequence[str] = (),
) -> list[Prediction]:
    """Swim each recording's measured kinematics with ``coefficients``; measured vs predicted speed.

    Each swim starts from the recording's measured initial state (no fitting on it).
    With ``covariance`` (of the coefficients ``fitted``, e.g. :attr:`Fit.covariance`)
    each prediction carries its 95 % band (:func:`symfish.identify.uncertainty.speed_band`).
    """
    idx = _check_names(fitted, coefficient_names(replay.model)) if covariance is not None else []
    out = []
    for case in cases:
        run = run_case(replay, case, np.asarray(coefficients, dtype=float), with_jacobian=covariance is not None)
        speed = predicted_speed(replay, case, run.poses)
        band: tuple[float | None, float | None] = (None, None)
        if covariance is not None:
            n = case.recording.n_frames
            band = speed_band(speed, speed_gradient(case.recording.t, run.J[:n, idx]), covariance)
        out.append(Prediction(case.recording.file, case.gait.f_hz, track_speed(case.track), speed, *band))
    return out
