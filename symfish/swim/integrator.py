"""Compiled swims: one step → ``mapaccum`` → one call per chunk of samples (or per batch), or CVODES.

:func:`build_integrator` turns a :class:`~symfish.swim.swimmer.SwimSystem`
into a CasADi Function ``swim(x0, p) → (y, x_end)``: a step of
:mod:`symfish.swim.step` (length ``dt_s``),
repeated ``K = output_dt/dt`` times in an inner ``mapaccum`` and sampled
every ``output_dt`` in an outer one, so a block of samples is one call with
no Python loop per step. Below the sampled outputs ``y`` carries one more row:
the positive servo work ``∫ max(Σ τ q̇, 0) dt`` (J) since ``x0``, summed at the
simulation rate (so power and cost of transport do not alias with the
samples). With ``compiled=True`` the function is generated as C and compiled
once (cached on disk, :mod:`symfish.swim.compiled`). ``batch=M`` maps it
over M parameter sets (``casadi`` ``map``) so a sweep is one call per chunk
of the grid. :func:`cvodes_chunk` is the same swim for a fish too stiff for
an explicit step: SUNDIALS CVODES over a block of samples.
Both are cached on the system (``SwimSystem.integrators``).

An RK4 step's time terms (the joint wave, the joints' geometry, ``D(q₀)``'s factors) are, from
the end of the smooth start on, :func:`~symfish.swim.steady_terms.steady_terms`' rebuild of them:
each joint's ``sin``/``cos`` from the chord fit's aim vector instead of ``atan2`` then ``sincos`` (the same values to
rounding). A sample whose steps all lie past that time takes the steady step (a ``casadi``
switch per sample, which runs one of the two), every other sample the plain one, so a swim
is the plain step's over the ramp, sample for sample, and the same swim to rounding after it
(``paper_fish_3d``'s helical wave: no ``atan2`` or ``atan`` left, two thirds of the ``sincos``).

Where one stage is large (:func:`~symfish.swim.step.stage_calls`: the 6-DOF fish), the step
calls one stage Function four times and its steady terms one Function twice rather than
repeating their code: the same values, one copy of each. The lane kernels inline them.

A compiled RK4 swim with time terms takes them, where GCC is installed, from one SIMD call per
sample (:func:`sample_lanes`: the time split at the sample's ``2K`` stage times, one time per
lane, glibc's libmvec for its trigonometry), and the sin/cos of its steps' start angles from
another (:func:`angle_lanes_of`); its steps then take the terms as inputs
(:func:`~symfish.swim.step.rk4_body`). The samples past the smooth start take them from a second
such call, of the steady terms (the same switch per sample: square roots and divisions in the
lanes instead of libmvec's ``sin``, ``cos`` and ``atan2``; the figures are on the benchmarks
page). The same swim to rounding (libmvec within 4 ulp of libm). Without GCC the steps compute
their own, as above.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import casadi as ca

from symfish.compile.lanes import LaneRollout, UnsupportedOperation
from symfish.compile.time_lanes import TimeLanes, angle_lanes, time_lanes
from symfish.infra.errors import CompileError
from symfish.swim.compiled import compile_c
from symfish.swim.steady_terms import SteadyTerms, steady_terms
from symfish.swim.step import ATOL, RTOL, build_step, cached_terms, rk4_body, time_split, turned_angles
from symfish.swim.swimmer import SwimSystem

__all__ = [
    "build_integrator",
    "sample_lanes",
    "angle_lanes_of",
    "build_lane_swim",
    "lane_swim_missing",
    "lane_swims_built",
    "cvodes_chunk",
]

_Kernel = TypeVar("_Kernel")  #: what :func:`_built_if_buildable` builds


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
    return system.built(key, lambda: _integrator(system, float(dt_s), K, N, compiled, batch, method))


def _integrator(
    system: SwimSystem, dt_s: float, K: int, N: int, compiled: bool, batch: int, method: str
) -> ca.Function:
    """:func:`build_integrator`'s Function, built: ``N`` samples of ``K`` steps of ``dt_s`` (s)."""
    out, nx, nT = merged(system.functions["output"]), system.n_x, cached_terms(system, method)
    xm, pm = ca.MX.sym("x", nx + nT + 1), ca.MX.sym("p", system.n_p)

    def sample(acc: ca.Function, *terms: ca.MX) -> ca.Function:  # K steps, then the outputs
        x_k = acc.mapaccum("steps", K)(xm, ca.repmat(pm, 1, K), *terms)[:, -1]
        return ca.Function("chunk", [xm, pm], [x_k, ca.vertcat(out(x_k[:nx], pm), x_k[-1])])

    lanes = sample_lanes(system, dt_s, K) if compiled and method == "rk4" and nT else None
    steady = _steady(system) if method == "rk4" and nT else None
    trig = angle_lanes_of(system) if lanes is not None else None
    steady_lanes = sample_lanes(system, dt_s, K, steady=True) if lanes is not None else None  # None: no rebuild
    if lanes is not None and steady_lanes is None:  # no steady lanes: the plain lanes throughout
        steady = None
    # with the lanes, the sample's time terms at its 2K stage times in one SIMD call; one step for both
    work = _step_work(system, dt_s, method, calls=True, given_terms=True, trig=trig) if lanes is not None else None

    def chunk_of(from_steady: bool) -> ca.Function:  # a sample whose time terms are the steady ones or not
        if work is not None:
            return sample(work, *(steady_lanes if from_steady else lanes).function(xm[0], pm))
        return sample(_step_work(system, dt_s, method, steady if from_steady else None, calls=True))

    if steady is None:
        chunk = chunk_of(False)
    elif not math.isfinite(steady.t_from_s):  # the rebuilt terms hold at every time: no plain step
        chunk = chunk_of(True)
    else:  # a sample's steps whose time terms are all from t_from_s on take them steady
        pick = ca.Function.conditional("chunk", [chunk_of(False)], chunk_of(True))
        steady_now = xm[0] + 0.5 * float(dt_s) >= steady.t_from_s
        chunk = ca.Function("chunk", [xm, pm], pick(steady_now, xm, pm))
    outer = chunk.mapaccum("samples", N)
    x0, p0 = ca.MX.sym("x0", nx), ca.MX.sym("p", system.n_p)
    terms = [time_split(system).terms(x0[0], p0)] if nT else []  # then handed on, step to step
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
    objects = [lane.object for lane in (lanes, steady_lanes, trig) if lane is not None]
    return compile_c(swim, objects)[0] if compiled else swim


def _step_work(
    system: SwimSystem,
    dt_s: float,
    method: str,
    steady: SteadyTerms | None = None,
    calls: bool = False,
    given_terms: bool = False,
    trig: TimeLanes | None = None,
) -> ca.Function:
    """``step_work(xw, p) → xw'``: one step on ``xw = (x, time terms, servo work)``, the work
    summed as ``h · max(P, 0)`` at the step's start; with ``steady`` (:func:`_steady`'s, of an RK4
    swim) the RK4 step whose time terms are those (valid from their ``t_from_s`` on: the caller picks
    the step). ``calls``: an RK4 step's stages, and the steady terms at its two times, as calls
    where :func:`~symfish.swim.step.stage_calls` (:func:`~symfish.swim.step.rk4_body`; the lane
    kernels, which emit none, take the default). ``given_terms``: the RK4 step
    ``step_work(xw, p, T2, T4) → xw'`` with its time terms at ``t + h/2`` and ``t + h`` as inputs
    (:func:`sample_lanes`'), and ``trig`` (:func:`angle_lanes_of`) the sin/cos of its start's angles."""
    nx, nT, h = system.n_x, cached_terms(system, method), float(dt_s)
    xw, p = ca.SX.sym("xw", nx + nT + 1), ca.SX.sym("p", system.n_p)  # state, time terms, work
    if given_terms:
        T = [ca.SX.sym("T2", nT), ca.SX.sym("T4", nT)]
        xp = rk4_body(system, h, calls, trig.function if trig is not None else None)(xw[: nx + nT], p, *T)
    else:
        T = []
        xp = build_step(system, h, method, calls, steady.terms if steady is not None else None)(xw[: nx + nT], p)
    ins = [xw, p, *T]
    return ca.Function("step_work", ins, [ca.vertcat(xp[: nx + nT], xw[-1] + h * ca.fmax(xp[-1], 0))])


def angle_lanes_of(system: SwimSystem) -> TimeLanes | None:
    """The sin and cos of the angles an RK4 step of ``system`` takes at its start
    (:func:`~symfish.swim.step.turned_angles`) as one SIMD call
    (:func:`symfish.compile.time_lanes.angle_lanes`), built once per system; None where it has none
    or it cannot be built (then the step calls ``sin`` and ``cos``)."""

    n = len(turned_angles(system))
    return _built_if_buildable(system, ("angle lanes",), lambda: angle_lanes(n, "swim_angles") if n else None)


def sample_lanes(system: SwimSystem, dt_s: float, K: int, steady: bool = False) -> TimeLanes | None:
    """The time terms of an RK4 swim's sample of ``K`` steps of ``dt_s`` (s) at its ``2K`` stage
    times, ``t + (i + ½) h`` and ``t + (i + 1) h`` for step ``i`` from the sample's start ``t``, as
    one SIMD call (:func:`symfish.compile.time_lanes.time_lanes` of the system's time split, or with
    ``steady`` of its steady rebuild, :func:`_steady`'s, valid from its ``t_from_s`` on:
    ``(T_half (n_T × K), T_full (n_T × K))``), built once per system, step and ``K``. None where it
    cannot be built (no GCC, an operation the lanes cannot emit, no steady rebuild): then the steps
    compute their own terms (the plain call) or take the plain call's throughout (the steady one)."""
    h = float(dt_s)
    offsets = ([h * (i + 0.5) for i in range(K)], [h * (i + 1) for i in range(K)])
    rebuilt = _steady(system) if steady else None
    if steady and rebuilt is None:
        return None

    def build() -> TimeLanes:
        terms = time_split(system).terms if rebuilt is None else rebuilt.terms
        return time_lanes(terms, offsets, "swim_sample_terms")

    return _built_if_buildable(system, ("sample lanes", h, int(K), bool(steady)), build)


def _built_if_buildable(system: SwimSystem, key: tuple, build: Callable[[], _Kernel]) -> _Kernel | None:
    """``system.built(key, build)``, or None (kept too) where ``build`` cannot emit an operation or
    its compiler fails (:class:`UnsupportedOperation`, :class:`CompileError`): a SIMD kernel
    that cannot be built leaves the caller its scalar path."""

    def guarded() -> _Kernel | None:
        try:
            return build()
        except (UnsupportedOperation, CompileError):
            return None

    return system.built(key, guarded)


def _steady(system: SwimSystem) -> SteadyTerms | None:
    """:func:`~symfish.swim.steady_terms.steady_terms` of the system's time split, built once per system."""
    return system.built(("steady terms",), lambda: steady_terms(time_split(system).terms))


def build_lane_swim(
    system: SwimSystem, duration_s: float, dt_s: float, output_dt_s: float, method: str = "rk4"
) -> LaneRollout | None:
    """:func:`build_integrator`'s swim for many parameter sets at once, one per SIMD lane
    (:class:`symfish.compile.lanes.LaneRollout`): ``swim(x0 (n_x × m), p (n_p × m)) →
    (y (m × N × n_y + 1), x_end (n_x × m))``, the same steps, outputs and work row, equal
    to the scalar kernel's up to rounding (libmvec's sin/cos/atan2). None where that kernel
    cannot be built (an operation it cannot emit, no compiler for it): then use
    :func:`build_integrator` with ``batch``."""
    key = _lanes_key(duration_s, dt_s, output_dt_s, method)
    K, N = key[2], key[3]

    def build() -> LaneRollout:
        nx, nT = system.n_x, cached_terms(system, method)
        out = merged(system.functions["output"])
        xw, p, x0 = ca.SX.sym("xw", nx + nT + 1), ca.SX.sym("p", system.n_p), ca.SX.sym("x0", nx)
        terms = [time_split(system).terms(x0[0], p)] if nT else []
        init = ca.Function("lane_init", [x0, p], [ca.vertcat(x0, *terms, 0)])
        sample = ca.Function("lane_out", [xw, p], [ca.vertcat(out(xw[:nx], p), xw[-1])])
        return LaneRollout(init, _step_work(system, dt_s, method), sample, f"swim_{method}", K, N, nx)

    return _built_if_buildable(system, key, build)


def _lanes_key(duration_s: float, dt_s: float, output_dt_s: float, method: str) -> tuple:
    K = max(1, round(output_dt_s / dt_s))
    return ("lanes", float(dt_s), K, max(1, math.ceil(duration_s / (K * dt_s) - 1e-9)), method)


def lane_swims_built(system: SwimSystem, swims: list[tuple], built: list[LaneRollout | None]) -> None:
    """Keep ``built[i]`` as :func:`build_lane_swim`'s answer for ``swims[i]`` (``(duration_s,
    dt_s, output_dt_s, method)``): kernels built by other processes (a LaneRollout pickles as its
    library), so this one only loads them."""
    for args, fn in zip(swims, built, strict=True):
        system.integrators.setdefault(_lanes_key(*args), fn)


def lane_swim_missing(system: SwimSystem, swims: list[tuple]) -> list[tuple]:
    """Those of ``swims`` (``(duration_s, dt_s, output_dt_s, method)``) this process has not built."""
    return [args for args in swims if _lanes_key(*args) not in system.integrators]


def merged(fn: ca.Function) -> ca.Function:
    """``fn`` (an SX Function) with its repeated subexpressions computed once (``casadi.cse``): the
    same values bit for bit. The outputs are assembled from parts that each evaluate the chain's
    geometry (the joint wave, the links' poses, the water's sweeps)."""
    args = [ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(fn.n_in())]
    return ca.Function(fn.name(), args, [ca.cse(e) for e in fn.call(args)], fn.name_in(), fn.name_out())


def cvodes_chunk(system: SwimSystem, output_dt_s: float, n: int, max_step_s: float) -> ca.Function:
    """``F(x0, p) → (xf (n_x × n), qf (1 × n))``: CVODES over n samples, qf the positive servo work."""

    def build() -> ca.Function:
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
        return ca.integrator("swim_cvodes", "cvodes", dae, 0.0, grid, opts)

    return system.built(("cvodes", float(output_dt_s), int(n), float(max_step_s)), build)
