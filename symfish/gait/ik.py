"""Inverse kinematics: joint angles that put the chain on the body-wave midline.

Two fits of the chain (see :mod:`symfish.gait.chain` for the wave frame, the
head held on the body axis, and the fit points):

* :func:`fit_closed_form` — the unconstrained recursive fit: from joint 1,
  each next joint (and the tail tip) is put on the midline at the segment's
  length (circle–curve intersection, Newton to convergence), and joint angles
  are differences of successive segment angles. All samples at once (NumPy).
* :class:`QPIK` — the least-squares fit with joint-angle limits and
  joint-speed limits ``|q_k − q_{k−1}| ≤ ω_max Δt``: per sample, Gauss–Newton
  on the lateral residuals ``r = y_p(q) − h(x_p(q), t)`` of the fit points,
  each step a small box-constrained QP ``min ½‖J d + r‖² + ½ μ‖d‖²`` solved by
  a persistent, warm-started sparse OSQP problem (or ``qpsolvers.solve_problem``
  with ``backend="qpsolvers"``). The damping ``μ`` vanishes at convergence,
  so it does not move the solution. With ``fast_path`` a step whose
  unconstrained minimiser is feasible skips the solver: for a convex QP that
  minimiser *is* the solution.

With the default fit points (joints 2..n and the tail tip, no interior
stations) the chain can reach the midline exactly and the QP equals the
closed form when no limit is active; with ``stations > 0`` the QP fits whole
links in the least-squares sense.

A model with pitch joints is fitted as its 3-D chain
(:mod:`symfish.gait.spatial`): the residuals are lateral and vertical,
``(y_p − h_y(x_p), z_p − h_z(x_p))``, of the units' far ends (with
``stations``: of every joint, the tail tip and the interior points), the
limits are the same, and the start is the 3-D closed form
(:func:`~symfish.gait.fit3d.fit_closed_form_3d`).
"""

from __future__ import annotations

import warnings

import numpy as np
import osqp
import qpsolvers
import scipy.sparse as sp

from symfish.gait.chain import PlanarChain, planar_chain
from symfish.gait.dimension import spatial_fit_needed
from symfish.gait.fit import fit_closed_form
from symfish.gait.ik_step import BACKENDS, IKOptions, step_function
from symfish.gait.spatial import SpatialChain
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.waves import Wave

__all__ = ["IKOptions", "QPIK", "build_qp_ik", "fit_closed_form", "BACKENDS"]

# An inexact step is corrected by the next Gauss–Newton iteration (the outer loop
# re-linearises and re-solves), so OSQP's iteration cap is not a failure.
_ACCEPTED = ("solved", "solved inaccurate", "maximum iterations reached")
_POLISH = "polishing" if int(osqp.__version__.split(".")[0]) >= 1 else "polish"
_OSQP_SETTINGS = {
    "verbose": False,
    "eps_abs": 1e-10,
    "eps_rel": 1e-10,
    _POLISH: False,
    "warm_starting": True,
    "max_iter": 10000,
    "check_termination": 5,
}


class QPIK:
    """A built QP-IK problem for one model and wave; :meth:`solve_sample` per sample.

    Build with :func:`build_qp_ik`. Holds a compiled "ik_step" Function
    (residuals, Jacobian, QP matrices and the unconstrained step in one call)
    and, for the OSQP backend, one persistent OSQP problem whose matrices and
    bounds are updated in place and warm-started. ``solver_calls`` counts the
    QPs handed to the solver (the rest took the fast path).
    """

    def __init__(self, chain: PlanarChain | SpatialChain, wave: Wave, options: IKOptions) -> None:
        options.check(chain.n_joints)
        self.chain, self.wave, self.options = chain, wave, options
        n = chain.n_joints
        self.lo = np.array(chain.angle_min_rad) if options.angle_limits else np.full(n, -np.pi)
        self.hi = np.array(chain.angle_max_rad) if options.angle_limits else np.full(n, np.pi)
        speeds = options.max_speed_rad_s
        speeds = chain.max_speed_rad_s if speeds is None else speeds
        self.max_speed = np.broadcast_to(np.asarray(speeds, dtype=float), (n,)).copy()
        self.function = step_function(chain, wave, options.stations, options.damping, options.head)
        m = self.function.size1_out(0)
        #: a square zero-residual problem (Gauss–Newton is Newton's method): see solve_sample
        self.square = options.stations == 0 and m == n
        self._in = (np.zeros(n), np.zeros(1), np.ascontiguousarray(wave.p, dtype=float))
        self._out = (np.zeros(m), np.zeros(m * n), np.zeros(n * (n + 1) // 2), np.zeros(n), np.zeros(n))
        self._buf, self._run = self.function.buffer()
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))
        cols, rows = np.tril_indices(n)
        pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        self._osqp = osqp.OSQP()
        self._osqp.setup(
            P=pattern, q=np.zeros(n), A=sp.identity(n, format="csc"), l=-np.ones(n), u=np.ones(n), **_OSQP_SETTINGS
        )
        # the C solver object: skips ~40 µs of Python overhead per call (public API as fallback)
        self._raw = getattr(self._osqp, "_solver", None)
        self.solver_calls = 0

    def linearise(self, q: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Lateral residuals r (m) of the fit points and ``J = ∂r/∂q`` (m/rad) at (q, t)."""
        self._evaluate(q, t)
        return self._out[0].copy(), self._out[1].reshape(self.chain.n_joints, -1).T.copy()

    def _evaluate(self, q: np.ndarray, t: float) -> None:
        self._in[0][:] = q
        self._in[1][0] = t
        self._run()

    def _osqp_solve(self, Px: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> tuple:
        if self._raw is not None:
            self._raw.update_data_mat(P_x=Px, P_i=None, A_x=None, A_i=None)
            self._raw.update_data_vec(q=c, l=lb, u=ub)
            self._raw.solve()
            return self._raw.solution.x, self._raw.info.status
        self._osqp.update(Px=Px, q=c, l=lb, u=ub)
        res = self._osqp.solve(raise_error=False)
        return res.x, res.info.status

    def _qp(self, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        """The step d of the current linearisation within ``[lb, ub]``."""
        _r, _J, Px, c, d = self._out
        if self.options.fast_path and np.all(d >= lb) and np.all(d <= ub):
            return d.copy()
        self.solver_calls += 1
        # P of order 1: OSQP's tolerances are absolute
        scale = 1.0 / max(float(abs(Px).max()), 1e-300)
        if self.options.backend == "qpsolvers":
            n = self.chain.n_joints
            cols, rows = np.tril_indices(n)
            P = np.zeros((n, n))
            P[rows, cols] = Px * scale
            P = P + np.triu(P, 1).T
            with warnings.catch_warnings():  # osqp's own deprecation notices
                warnings.simplefilter("ignore")
                problem = qpsolvers.Problem(sp.csc_matrix(P), c * scale, lb=lb, ub=ub)
                solution = qpsolvers.solve_problem(problem, solver="osqp", **_OSQP_SETTINGS)
            d, status = solution.x, solution.extras["info"].status
        else:
            d, status = self._osqp_solve(Px * scale, c * scale, lb, ub)
        if d is None or status not in _ACCEPTED or not np.isfinite(d).all():
            raise GaitError("the IK QP did not solve", [BadValue("solver status", status, "solved")])
        return np.clip(d, lb, ub)

    def bounds(self, q_prev: np.ndarray | None, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint bounds (rad) of the next sample: angle limits ∩ speed limits around q_prev."""
        lo, hi = self.lo, self.hi
        if q_prev is not None and self.options.speed_limits:
            lo = np.maximum(lo, q_prev - self.max_speed * dt)
            hi = np.minimum(hi, q_prev + self.max_speed * dt)
        return lo, hi

    def solve_sample(
        self, t: float, guess: np.ndarray, lo: np.ndarray, hi: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Gauss–Newton from ``guess`` within ``[lo, hi]``: angles (rad) and the active mask.

        Stops once a step is below ``tol_rad``, or, for the default fit (no
        interior stations: a square zero-residual problem, where Gauss–Newton
        is Newton's method and converges quadratically) after a step ``s``
        that touched no bound with ``10 s² ≤ 1e-3 tol_rad``: the error left
        is then below ``1e-3 tol_rad``. At 1 kHz this is one step per sample.
        """
        q = np.minimum(np.maximum(guess, lo), hi)
        tol = self.options.tol_rad
        quadratic = self.square
        for _ in range(self.options.iterations):
            self._evaluate(q, t)
            d = self._qp(lo - q, hi - q)
            q = np.minimum(np.maximum(q + d, lo), hi)
            step = abs(d).max()
            if step < tol:
                break
            if quadratic and 1e4 * step * step <= tol and not self._touches(q, lo, hi).any():
                break
        return q, self._touches(q, lo, hi)

    @staticmethod
    def _touches(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return (q <= lo + 1e-9) | (q >= hi - 1e-9)

    def solve(
        self,
        t: np.ndarray,
        start: np.ndarray | None = None,
        q_prev: np.ndarray | None = None,
        reference: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Angles ``(N, n)`` and active masks at uniform times ``t``, warm-started in sequence.

        ``start``: initial guess at ``t[0]`` (default: the closed-form fit);
        ``q_prev``: the angles one sample before ``t[0]`` (its speed limit
        applies). Each later guess extrapolates the last solutions
        (quadratically), which leaves one Gauss–Newton step per sample.
        ``reference``: a previous solution on the same times; once three
        successive samples agree with it to 1e-12 rad the rest is copied (each
        sample depends on the past only through its predecessor).
        """
        n, N = self.chain.n_joints, len(t)
        dt = float(t[1] - t[0]) if N > 1 else 0.0
        q, active = np.zeros((N, n)), np.zeros((N, n), dtype=bool)
        hist = [] if q_prev is None else [np.asarray(q_prev, dtype=float)]
        if start is None and not hist:
            start = fit_closed_form(self.chain, self.wave, t[:1], self.options.head)[0]
        same = 0
        for k in range(N):
            if len(hist) >= 3:
                guess = 3 * hist[-1] - 3 * hist[-2] + hist[-3]
            elif len(hist) == 2:
                guess = 2 * hist[-1] - hist[-2]
            else:
                guess = hist[-1] if start is None or hist else start
            lo, hi = self.bounds(hist[-1] if hist else None, dt)
            q[k], active[k] = self.solve_sample(float(t[k]), guess, lo, hi)
            hist = [*hist[-2:], q[k]]
            if reference is not None:
                same = same + 1 if np.abs(q[k] - reference[k]).max() <= 1e-12 else 0
                if same >= 3:
                    q[k + 1 :] = reference[k + 1 :]
                    active[k + 1 :] = self._touches_all(reference, k + 1, dt)
                    break
        return q, active

    def _touches_all(self, q: np.ndarray, start: int, dt: float) -> np.ndarray:
        """Active masks of stored samples ``q[start:]`` (their bounds from their predecessors)."""
        lo = np.broadcast_to(self.lo, q[start:].shape)
        hi = np.broadcast_to(self.hi, q[start:].shape)
        if self.options.speed_limits:
            lo = np.maximum(lo, q[start - 1 : -1] - self.max_speed * dt)
            hi = np.minimum(hi, q[start - 1 : -1] + self.max_speed * dt)
        return self._touches(q[start:], lo, hi)


def build_qp_ik(model: FishModel, wave: Wave, options: IKOptions | None = None) -> QPIK:
    """Build the QP fit of ``model``'s chain to ``wave`` (see :class:`QPIK`).

    A model with pitch joints gets its :class:`~symfish.gait.spatial.SpatialChain`
    (3-D residuals, head on the axis); a yaw-only model and a 3-D wave is a GaitError.
    """
    options = options or IKOptions()
    spatial = spatial_fit_needed(model, wave.family)
    if spatial is not None and options.head != "axis":
        raise GaitError(
            "the 3-D chain fit holds the head on the body axis",
            [BadValue("head", options.head, "'axis' for a chain with pitch joints")],
        )
    return QPIK(planar_chain(model) if spatial is None else spatial, wave, options)
