"""Compiled fixed-step swims: RK4 step → ``mapaccum`` → one call per swim (or per batch).

:func:`build_integrator` turns a :class:`~symfish.swim.system.SwimSystem`
into a CasADi Function ``swim(x0, p) → (y, x_end)``: a classical RK4 step
(``dt_s``), repeated ``K = output_dt/dt`` times in an inner ``mapaccum`` and
sampled every ``output_dt`` in an outer one, so the whole swim is one call with
no Python loop per step. With ``compiled=True`` the function is generated as C
and compiled once (cached on disk, :mod:`symfish.swim.compiled`). ``batch=M``
maps it over M parameter sets (``casadi`` ``map``) so a sweep is one call per
chunk of the grid.

:func:`simulate` runs one swim and returns a :class:`SwimResult`; a swim that
goes non-finite or faster than ``max_speed`` raises
:class:`~symfish.errors.SimulationError` (no NaN is ever returned).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.errors import SimulationError
from symfish.swim.compiled import compile_c
from symfish.swim.system import SwimSystem

__all__ = ["SwimResult", "build_integrator", "simulate", "simulate_batch", "truncate_at_target",
           "result_from_outputs"]


@dataclass(frozen=True)
class SwimResult:
    """A sampled swim. Arrays have one row per sample (``t`` in s).

    ``q``/``dq`` (N×nq: m, rad / m/s, rad/s), ``tau`` joint torques (N·m),
    ``Q`` hydrodynamic generalised forces, ``servo_power`` / ``water_power``
    (W), ``com`` and ``tip`` (N×2, m), ``delta`` heading offset (rad).
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    Q: np.ndarray
    servo_power: np.ndarray
    water_power: np.ndarray
    com: np.ndarray
    tip: np.ndarray
    delta: np.ndarray
    n_base: int = 3
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def xy(self) -> np.ndarray:
        """The trajectory used by the metrics: the centre of mass (N×2, m)."""
        return self.com

    @property
    def heading(self) -> np.ndarray:
        """Head yaw ψ (rad) per sample."""
        return self.q[:, self.n_base - 1] if self.n_base == 3 else self.q[:, 3]

    def mean_velocity(self, t_from: float) -> np.ndarray:
        """Mean COM velocity (m/s, x y) from time ``t_from`` to the end."""
        i = int(np.searchsorted(self.t, t_from))
        if i >= len(self.t) - 1:
            raise SimulationError(f"no samples after t = {t_from} s")
        return (self.com[-1] - self.com[i]) / (self.t[-1] - self.t[i])


def build_integrator(system: SwimSystem, duration_s: float, dt_s: float = 1e-3,
                     output_dt_s: float = 0.01, compiled: bool = True,
                     batch: int = 1) -> ca.Function:
    """Function ``swim(x0, p) → (y (n_y × N·batch), x_end)`` for N = duration/output_dt samples."""
    K = max(1, round(output_dt_s / dt_s))
    N = max(1, math.ceil(duration_s / (K * dt_s) - 1e-9))
    key = (float(dt_s), K, N, bool(compiled), int(batch))
    if key in system.integrators:
        return system.integrators[key]
    rhs, out = system.functions["rhs"], system.functions["output"]
    x, p = ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
    h = float(dt_s)
    k1 = rhs(x, p)
    k2 = rhs(x + h / 2 * k1, p)
    k3 = rhs(x + h / 2 * k2, p)
    k4 = rhs(x + h * k3, p)
    step = ca.Function("rk4", [x, p], [ca.cse(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))])
    xm, pm = ca.MX.sym("x", system.n_x), ca.MX.sym("p", system.n_p)
    inner = step.mapaccum("steps", K)
    x_k = inner(xm, ca.repmat(pm, 1, K))[:, -1]
    chunk = ca.Function("chunk", [xm, pm], [x_k, out(x_k, pm)])
    outer = chunk.mapaccum("samples", N)
    X, Y = outer(xm, ca.repmat(pm, 1, N))
    swim = ca.Function("swim", [xm, pm], [Y, X[:, -1]], ["x0", "p"], ["y", "x_end"])
    if batch > 1:
        swim = swim.map(batch, "serial")
        swim = ca.Function(f"swim_batch{batch}", [xm := ca.MX.sym("x0", system.n_x, batch),
                                                   pm := ca.MX.sym("p", system.n_p, batch)],
                           swim(xm, pm), ["x0", "p"], ["y", "x_end"])
    fn = compile_c(swim)[0] if compiled else swim
    system.integrators[key] = fn
    return fn


def result_from_outputs(system: SwimSystem, y: np.ndarray, y0: np.ndarray,
                        max_speed: float = 50.0) -> SwimResult:
    """Unpack a (n_y × N) output block (plus the initial sample y0) into a SwimResult."""
    Y = np.hstack([np.asarray(y0).reshape(-1, 1), np.asarray(y)]).T
    s = system.output_slices
    bad = ~np.isfinite(Y).all(axis=1)
    nb = system.n_base
    fast = np.abs(Y[:, s["dq"]][:, : nb - 1 if nb == 3 else 3]).max(axis=1) > max_speed
    if bad.any() or fast.any():
        i = int(np.argmax(bad | fast))
        raise SimulationError(
            f"the swim diverged at t = {Y[i, 0]:.4g} s ("
            + ("non-finite state" if bad[i] else f"base speed above {max_speed} m/s")
            + "); reduce dt_s or check the gait and the model")
    col = lambda k: Y[:, s[k]]  # noqa: E731
    one = lambda k: Y[:, s[k]][:, 0]  # noqa: E731
    return SwimResult(t=Y[:, 0], q=col("q"), dq=col("dq"), tau=col("tau"), Q=col("Q"),
                      servo_power=one("servo_power"), water_power=one("water_power"),
                      com=col("com"), tip=col("tip"), delta=one("delta"), n_base=nb,
                      meta={"mode": system.mode, "model": system.model_name})


def simulate(system: SwimSystem, wave_params: np.ndarray | list[float], duration_s: float,
             *, pose: tuple[float, ...] | None = None, dt_s: float = 1e-3,
             output_dt_s: float = 0.01, compiled: bool = True) -> SwimResult:
    """One swim of ``duration_s`` seconds from ``pose`` (base coordinates, default 0) at rest."""
    p = system.params(wave_params)
    pose_v = np.zeros(system.n_base) if pose is None else np.asarray(pose, dtype=float)
    x0 = np.asarray(system.functions["initial"](pose_v, p)).ravel()
    fn = build_integrator(system, duration_s, dt_s, output_dt_s, compiled)
    y, _ = fn(x0, p)
    y0 = np.asarray(system.functions["output"](x0, p)).ravel()
    return result_from_outputs(system, np.asarray(y), y0)


def simulate_batch(system: SwimSystem, wave_params: np.ndarray, duration_s: float,
                   *, dt_s: float = 5e-3, output_dt_s: float = 0.05,
                   compiled: bool = True) -> list[SwimResult]:
    """Swims for each row of ``wave_params`` (M × n_wave) in one mapped call, from rest at 0."""
    W = np.atleast_2d(np.asarray(wave_params, dtype=float))
    M = W.shape[0]
    P = np.stack([system.params(w) for w in W], axis=1)
    init = system.functions["initial"].map(M)
    X0 = np.asarray(init(np.zeros((system.n_base, M)), P))
    fn = build_integrator(system, duration_s, dt_s, output_dt_s, compiled, batch=M)
    Y, _ = fn(X0, P)
    Y = np.asarray(Y)
    N = Y.shape[1] // M
    Y0 = np.asarray(system.functions["output"].map(M)(X0, P))
    return [result_from_outputs(system, Y[:, i * N:(i + 1) * N], Y0[:, i]) for i in range(M)]


def truncate_at_target(result: SwimResult, target: tuple[float, float],
                       radius_m: float) -> tuple[SwimResult, bool]:
    """The swim up to the first sample within ``radius_m`` of ``target``, and whether it arrived."""
    d = np.hypot(result.com[:, 0] - target[0], result.com[:, 1] - target[1])
    hit = np.flatnonzero(d <= radius_m)
    if hit.size == 0:
        return result, False
    n = int(hit[0]) + 1
    arrays = {k: getattr(result, k)[:n] for k in ("t", "q", "dq", "tau", "Q", "servo_power",
                                                 "water_power", "com", "tip", "delta")}
    return SwimResult(**arrays, n_base=result.n_base, meta=dict(result.meta)), True
