"""Compiled swims: one step → ``mapaccum`` → one call per chunk of samples (or per batch).

:func:`build_integrator` turns a :class:`~symfish.swim.system.SwimSystem`
into a CasADi Function ``swim(x0, p) → (y, x_end)``: an RK4 step of
:mod:`symfish.swim.step` (length ``dt_s``),
repeated ``K = output_dt/dt`` times in an inner ``mapaccum`` and sampled
every ``output_dt`` in an outer one, so a block of samples is one call with
no Python loop per step. Below the sampled outputs ``y`` carries one more row:
the positive servo work ``∫ max(Σ τ q̇, 0) dt`` (J) since ``x0``, summed at the
simulation rate (so power and cost of transport do not alias with the
samples). With ``compiled=True`` the function is generated as C and compiled
once (cached on disk, :mod:`symfish.swim.compiled`). ``batch=M`` maps it
over M parameter sets (``casadi`` ``map``) so a sweep is one call per chunk
of the grid.

:func:`simulate` runs one swim: the step is chosen from the model
(:func:`symfish.swim.step.choose_step`; ``dt_s`` is an upper bound; a fish
too stiff for RK4 is integrated by CVODES, :func:`cvodes_chunk`), the
rollout runs in chunks of at most ``CHUNK_SAMPLES`` samples (checked as they
come, so a diverging swim stops early) and a swim keeps at most
``MAX_SAMPLES`` samples — a longer one is refused up front. A swim that
goes non-finite or faster than ``max_speed`` raises
:class:`~symfish.infra.errors.SimulationError` naming the model, family, time and
state (no NaN is ever returned). On a 6-DOF base a sample with pitch
``|θ| > PITCH_LIMIT_RAD`` (85°) raises too: the Z-Y-X Euler angles are
singular at ±90° (yaw and roll become one axis, their rates unbounded), so
the swim stops, naming time and state, before the integrator meets it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from symfish.infra.errors import BadValue, SimulationError
from symfish.swim.compiled import compile_c
from symfish.swim.step import ATOL, RK4_FLOOR_S, RK4_FLOOR_VM_S, RTOL, StepChoice, build_step, cached_terms, choose_step
from symfish.swim.swimmer import SwimSystem

__all__ = [
    "SwimResult",
    "build_integrator",
    "simulate",
    "simulate_batch",
    "truncate_at_target",
    "result_from_outputs",
    "rollout",
    "step_for",
    "cvodes_chunk",
    "sample_count",
    "MAX_SAMPLES",
    "CHUNK_SAMPLES",
    "PITCH_LIMIT_RAD",
]

#: The most samples one swim keeps (≈ 70 MB for a 6-joint fish); longer swims are refused.
MAX_SAMPLES = 200_000
#: Samples per compiled call of a chunked rollout.
CHUNK_SAMPLES = 2000
#: A 6-DOF swim whose pitch exceeds this (rad, 85°) is stopped: Z-Y-X Euler angles are singular at 90°.
PITCH_LIMIT_RAD = math.radians(85.0)


@dataclass(frozen=True)
class SwimResult:
    """A sampled swim. Arrays have one row per sample (``t`` in s).

    ``q``/``dq`` (N×nq: m, rad / m/s, rad/s), ``tau`` joint torques (N·m),
    ``Q`` hydrodynamic generalised forces, ``servo_power`` / ``water_power``
    (W), ``com`` and ``tip`` (m; N×2 (x, y) for a planar fish, N×3 (x, y, z)
    on a 6-DOF base), ``delta`` heading offset (rad),
    ``servo_work`` the positive servo work since the start (J), integrated
    at the simulation rate. ``meta`` names the model, mode, method and step.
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
    servo_work: np.ndarray | None = None

    @property
    def xy(self) -> np.ndarray:
        """The centre of mass seen from above (N×2, m: x, y); :attr:`com` is the full path."""
        return self.com[:, :2]

    @property
    def xyz(self) -> np.ndarray:
        """The centre of mass in 3-D (N×3, m); z = 0 for a planar fish."""
        return self.com if self.com.shape[1] == 3 else np.c_[self.com, np.zeros(len(self.com))]

    @property
    def heading(self) -> np.ndarray:
        """Head yaw ψ (rad) per sample."""
        return self.q[:, self.n_base - 1] if self.n_base == 3 else self.q[:, 3]

    @property
    def attitude(self) -> np.ndarray:
        """Head yaw, pitch, roll (ψ, θ, φ; rad) per sample (N×3; pitch and roll 0 for a planar fish)."""
        if self.n_base == 3:
            return np.c_[self.heading, np.zeros((len(self.t), 2))]
        return self.q[:, 3:6]

    def mean_velocity(self, t_from: float) -> np.ndarray:
        """Mean COM velocity (m/s; x y, plus z on a 6-DOF base) from time ``t_from`` to the end."""
        i = int(np.searchsorted(self.t, t_from))
        if i >= len(self.t) - 1:
            raise SimulationError(f"no samples after t = {t_from} s")
        return (self.com[-1] - self.com[i]) / (self.t[-1] - self.t[i])


def build_integrator(
    system: SwimSystem,
    duration_s: float,
    dt_s: float = 1e-3,
    output_dt_s: float = 0.01,
    compiled: bool = True,
    batch: int = 1,
    method: str = "rk4",
) -> ca.Function:
    """Function ``swim(x0, p) → (y (n_y+1 × N·batch), x_end)`` for N = duration/output_dt samples.

    The last row of ``y`` is the positive servo work since ``x0`` (J).
    """
    K = max(1, round(output_dt_s / dt_s))
    N = max(1, math.ceil(duration_s / (K * dt_s) - 1e-9))
    key = (float(dt_s), K, N, bool(compiled), int(batch), method)
    if key in system.integrators:
        return system.integrators[key]
    out, nx, nT = system.functions["output"], system.n_x, cached_terms(system)
    step = build_step(system, float(dt_s), method)
    xw, p = ca.SX.sym("xw", nx + nT + 1), ca.SX.sym("p", system.n_p)  # state, time terms, work
    xp = step(xw[: nx + nT], p)
    h = float(dt_s)
    acc = ca.Function("step_work", [xw, p], [ca.vertcat(xp[: nx + nT], xw[-1] + h * ca.fmax(xp[-1], 0))])
    xm, pm = ca.MX.sym("x", nx + nT + 1), ca.MX.sym("p", system.n_p)
    x_k = acc.mapaccum("steps", K)(xm, ca.repmat(pm, 1, K))[:, -1]
    chunk = ca.Function("chunk", [xm, pm], [x_k, ca.vertcat(out(x_k[:nx], pm), x_k[-1])])
    outer = chunk.mapaccum("samples", N)
    x0, p0 = ca.MX.sym("x0", nx), ca.MX.sym("p", system.n_p)
    terms = [system.functions["time_terms"](x0[0], p0)] if nT else []  # then handed on, step to step
    X, Y = outer(ca.vertcat(x0, *terms, 0), ca.repmat(p0, 1, N))
    swim = ca.Function("swim", [x0, p0], [Y, X[:nx, -1]], ["x0", "p"], ["y", "x_end"])
    if batch > 1:
        swim = swim.map(batch, "serial")
        swim = ca.Function(
            f"swim_batch{batch}",
            [xm := ca.MX.sym("x0", nx, batch), pm := ca.MX.sym("p", system.n_p, batch)],
            swim(xm, pm),
            ["x0", "p"],
            ["y", "x_end"],
        )
    fn = compile_c(swim)[0] if compiled else swim
    system.integrators[key] = fn
    return fn


def _fail(system: SwimSystem, Y: np.ndarray, max_speed: float) -> None:
    """Raise SimulationError at the first non-finite, too fast or (6-DOF) near-vertical sample of Y."""
    s, nb = system.output_slices, system.n_base
    bad = ~np.isfinite(Y).all(axis=1)
    with np.errstate(invalid="ignore"):
        fast = np.abs(Y[:, s["dq"]][:, : nb - 1 if nb == 3 else 3]).max(axis=1) > max_speed
        steep = np.abs(Y[:, s["q"].start + 4]) > PITCH_LIMIT_RAD if nb == 6 else np.zeros(len(Y), bool)
    if not (bad.any() or fast.any() or steep.any()):
        return
    i = int(np.argmax(bad | fast | steep))
    last = Y[i] if not bad[i] else (Y[i - 1] if i > 0 else Y[i])
    fam = f", {system.family}" if system.family else ""
    state = (
        f"state at t = {last[0]:.4g} s: q = {np.array2string(last[s['q']], precision=4)}, "
        f"dq = {np.array2string(last[s['dq']], precision=4)}"
    )
    if steep[i] and not bad[i]:
        raise SimulationError(
            f"the swim of {system.model_name} ({system.mode} mode{fam}) pitched to "
            f"{math.degrees(Y[i, s['q'].start + 4]):.1f}° at t = {Y[i, 0]:.4g} s, beyond "
            f"±{math.degrees(PITCH_LIMIT_RAD):.0f}°: the Z-Y-X Euler angles of the 6-DOF base are "
            f"singular at ±90°; {state}",
            [BadValue("theta_rad", float(Y[i, s["q"].start + 4]), f"|θ| ≤ {PITCH_LIMIT_RAD:.4f} rad")],
        )
    raise SimulationError(
        f"the swim of {system.model_name} ({system.mode} mode{fam}) diverged at "
        f"t = {Y[i, 0]:.4g} s ("
        + ("non-finite state" if bad[i] else f"base speed above {max_speed} m/s")
        + f"); {state}; try a smaller dt bound or check the gait and the model"
        + (
            "; the pitch was near ±90°, where the Euler angles are singular"
            if nb == 6 and abs(last[s["q"].start + 4]) > math.radians(60.0)
            else ""
        ),
        [BadValue("t_s", float(Y[i, 0]), "a finite swim")],
    )


def result_from_outputs(
    system: SwimSystem, y: np.ndarray, y0: np.ndarray, max_speed: float = 50.0, meta: dict | None = None
) -> SwimResult:
    """Unpack a (n_y [+1 work row] × N) output block (plus the initial sample y0) into a SwimResult."""
    y = np.asarray(y)
    y0 = np.asarray(y0, dtype=float).ravel()
    if y.shape[0] == y0.size + 1:
        y0 = np.r_[y0, 0.0]
    Y = np.hstack([y0.reshape(-1, 1), y]).T
    _fail(system, Y, max_speed)
    s = system.output_slices
    col = lambda k: Y[:, s[k]]  # noqa: E731
    one = lambda k: Y[:, s[k]][:, 0]  # noqa: E731
    work = Y[:, -1] if Y.shape[1] > s["delta"].stop else None
    return SwimResult(
        t=Y[:, 0],
        q=col("q"),
        dq=col("dq"),
        tau=col("tau"),
        Q=col("Q"),
        servo_power=one("servo_power"),
        water_power=one("water_power"),
        com=col("com"),
        tip=col("tip"),
        delta=one("delta"),
        n_base=system.n_base,
        meta={"mode": system.mode, "model": system.model_name, "family": system.family, **(meta or {})},
        servo_work=work,
    )


def step_for(
    system: SwimSystem, p: np.ndarray, dt_s: float, output_dt_s: float, method: str = "auto", compiled: bool = True
) -> StepChoice:
    """The step to use: chosen from the model (``method="auto"``, ``dt_s`` a bound) or as given."""
    if method == "auto":
        return choose_step(system, p, dt_s, output_dt_s, RK4_FLOOR_S if compiled else RK4_FLOOR_VM_S)
    K = max(1, round(output_dt_s / dt_s))
    return StepChoice(method, output_dt_s / K, K, float("nan"))


def sample_count(duration_s: float, output_dt_s: float) -> int:
    """Samples of a swim; SimulationError for a bad duration or more than ``MAX_SAMPLES``."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise SimulationError(
            "a swim needs a positive, finite duration", [BadValue("duration_s", duration_s, "> 0 (s)")]
        )
    n = max(1, math.ceil(duration_s / output_dt_s - 1e-9))
    if n > MAX_SAMPLES:
        raise SimulationError(
            f"a swim of {duration_s:g} s sampled every {output_dt_s:g} s has {n} samples; "
            f"symfish keeps at most {MAX_SAMPLES}",
            [BadValue("duration_s", duration_s, f"≤ {MAX_SAMPLES * output_dt_s:g} s at this sampling")],
        )
    return n


def cvodes_chunk(system: SwimSystem, output_dt_s: float, n: int, max_step_s: float) -> ca.Function:
    """``F(x0, p) → (xf (n_x × n), qf (1 × n))``: CVODES over n samples, qf the positive servo work."""
    key = ("cvodes", float(output_dt_s), int(n), float(max_step_s))
    if key not in system.integrators:
        x, p = ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
        dae = {
            "x": x,
            "p": p,
            "ode": system.functions["rhs"](x, p),
            "quad": ca.fmax(system.functions["power"](x, p), 0),
        }
        grid = [output_dt_s * (i + 1) for i in range(n)]
        opts = {
            "abstol": ATOL,
            "reltol": RTOL,
            "max_step_size": float(max_step_s),
            "max_num_steps": 1_000_000,
            "disable_internal_warnings": True,
        }
        system.integrators[key] = ca.integrator("swim_cvodes", "cvodes", dae, 0.0, grid, opts)
    return system.integrators[key]


def _cvodes_blocks(
    system: SwimSystem, p: np.ndarray, x: np.ndarray, n_samples: int, choice: StepChoice, chunk: int
) -> Iterator[np.ndarray]:
    nc = min(n_samples, chunk)
    F = cvodes_chunk(system, choice.per_sample * choice.dt_s, nc, choice.dt_s)
    out = system.functions["output"].map(nc)
    left = n_samples
    while left > 0:
        try:
            r = F(x0=x, p=p)
        except RuntimeError as e:
            fam = f", {system.family}" if system.family else ""
            raise SimulationError(
                f"the swim of {system.model_name} ({system.mode} mode{fam}) failed in CVODES "
                f"after t = {x[0]:.4g} s; state there: {np.array2string(x, precision=4)} "
                f"({str(e).splitlines()[0][:120]})"
            ) from None
        xf = np.asarray(r["xf"])
        Y = np.vstack([np.asarray(out(xf, np.repeat(p[:, None], nc, axis=1))), np.asarray(r["qf"])]).T[: min(nc, left)]
        x = xf[:, -1].copy()
        left -= Y.shape[0]
        yield Y


def rollout(
    system: SwimSystem,
    p: np.ndarray,
    x0: np.ndarray,
    n_samples: int,
    choice: StepChoice,
    compiled: bool = True,
    chunk: int = CHUNK_SAMPLES,
) -> Iterator[np.ndarray]:
    """Output blocks (samples × (n_y + 1), the last column the servo work since x0, J) of a swim.

    Runs ``n_samples`` samples in compiled chunks of at most ``chunk``;
    each block is checked for divergence before it is yielded.
    """
    if choice.method == "cvodes":
        work = 0.0
        for Y in _cvodes_blocks(
            system, np.asarray(p, dtype=float), np.asarray(x0, dtype=float).ravel(), n_samples, choice, chunk
        ):
            _fail(system, Y, 50.0)
            Y[:, -1] += work
            work = float(Y[-1, -1])
            yield Y
        return
    n_chunks = max(1, math.ceil(n_samples / chunk))
    nc = math.ceil(n_samples / n_chunks)
    fn = build_integrator(
        system,
        nc * choice.per_sample * choice.dt_s,
        choice.dt_s,
        choice.per_sample * choice.dt_s,
        compiled,
        method=choice.method,
    )
    # Called through a buffer: CasADi reads x, p and writes y, x_end in these arrays' memory
    # (y column-major = an (N, n_y + 1) C array), with no DM round trip (~9 ms per 60 s swim).
    x = np.array(x0, dtype=float).ravel()
    pv = np.array(p, dtype=float).ravel()  # copies: the caller may change p while this runs
    y, x_end = np.empty((fn.size2_out(0), fn.size1_out(0))), np.empty(fn.size1_out(1))
    buf, call = fn.buffer()
    for i, a in enumerate((x, pv)):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate((y, x_end)):
        buf.set_res(i, memoryview(a))
    work, left = 0.0, n_samples
    while left > 0:
        call()
        Y = y[: min(nc, left)].copy()
        _fail(system, Y, 50.0)
        Y[:, -1] += work
        work = float(Y[-1, -1])
        x[:] = x_end
        left -= Y.shape[0]
        yield Y


def simulate(
    system: SwimSystem,
    wave_params: np.ndarray | list[float],
    duration_s: float,
    *,
    pose: tuple[float, ...] | None = None,
    dt_s: float = 1e-3,
    output_dt_s: float = 0.01,
    compiled: bool = True,
    method: str = "auto",
) -> SwimResult:
    """One swim of ``duration_s`` s from ``pose`` (base coordinates, default 0) at rest.

    ``dt_s`` bounds the step (``method="auto"``, the default) or is the step
    of ``method`` ("rk4"; "cvodes": its bound); samples every ``output_dt_s``
    (rounded to a whole number of steps).
    """
    p = system.params(wave_params)
    n = sample_count(duration_s, output_dt_s)
    choice = step_for(system, p, dt_s, output_dt_s, method, compiled)
    pose_v = np.zeros(system.n_base) if pose is None else np.asarray(pose, dtype=float)
    x0 = np.asarray(system.functions["initial"](pose_v, p)).ravel()
    blocks = list(rollout(system, p, x0, n, choice, compiled))
    y0 = np.asarray(system.functions["output"](x0, p)).ravel()
    meta = {"method": choice.method, "dt_s": choice.dt_s, "stiffness_per_s": choice.stiffness_per_s}
    return result_from_outputs(system, np.vstack(blocks).T, y0, meta=meta)


def simulate_batch(
    system: SwimSystem,
    wave_params: np.ndarray,
    duration_s: float,
    *,
    dt_s: float = 5e-3,
    output_dt_s: float = 0.05,
    compiled: bool = True,
    method: str = "rk4",
) -> list[SwimResult]:
    """Swims for each row of ``wave_params`` (M × n_wave) in one mapped call, from rest at 0."""
    W = np.atleast_2d(np.asarray(wave_params, dtype=float))
    M = W.shape[0]
    P = np.stack([system.params(w) for w in W], axis=1)
    init = system.functions["initial"].map(M)
    X0 = np.asarray(init(np.zeros((system.n_base, M)), P))
    fn = build_integrator(system, duration_s, dt_s, output_dt_s, compiled, batch=M, method=method)
    Y, _ = fn(X0, P)
    Y = np.asarray(Y)
    N = Y.shape[1] // M
    Y0 = np.asarray(system.functions["output"].map(M)(X0, P))
    return [result_from_outputs(system, Y[:, i * N : (i + 1) * N], Y0[:, i]) for i in range(M)]


def truncate_at_target(result: SwimResult, target: tuple[float, ...], radius_m: float) -> tuple[SwimResult, bool]:
    """The swim up to the first sample within ``radius_m`` of ``target``, and whether it arrived.

    A 2-D target (x, y) is compared with the COM seen from above; a 3-D one with its 3-D path.
    """
    tgt = np.asarray(target, dtype=float)
    d = np.linalg.norm((result.xyz if tgt.size == 3 else result.xy) - tgt, axis=1)
    hit = np.flatnonzero(d <= radius_m)
    if hit.size == 0:
        return result, False
    n = int(hit[0]) + 1
    arrays = {
        k: getattr(result, k)[:n]
        for k in ("t", "q", "dq", "tau", "Q", "servo_power", "water_power", "com", "tip", "delta")
    }
    work = None if result.servo_work is None else result.servo_work[:n]
    return SwimResult(**arrays, n_base=result.n_base, meta=dict(result.meta), servo_work=work), True
