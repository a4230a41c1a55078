"""Benchmark: batched inverse dynamics of the paper fish vs Pinocchio and adam-robotics.

Water off (the rigid chain, which the peers can model). Prints one JSON line
per measurement (``bench`` names it); times are the minimum over repeats, in
µs per state, because the 2 cores are shared. Variants, all on the same random
states (``q`` uniform in ±π, ``dq``, ``ddq`` standard normal):

* ``symfish`` — ``Dynamics.inverse_dynamics`` (recursive Newton–Euler in SX,
  ``symfish.compile.functions.rnea_function``) in
  a :class:`~symfish.compile.batch.BatchedFunction` with its default SIMD
  kernel (:mod:`symfish.compile.simd`: the SX instruction list as one C loop
  vectorised across states, libmvec sin/cos, IEEE arithmetic) on the user
  layout (N, nq), one state per row (the kernel transposes blocks of 16 states
  internally), 1 and 2 threads;
* ``symfish columns`` — the same kernel on (nq, N) arrays (``layout="columns"``,
  the transpose made once outside the timing); ``symfish columns incl. numpy
  transpose`` times ``np.ascontiguousarray(x.T)`` of the three inputs too;
* ``symfish scalar`` — ``BatchedFunction(simd=False)``: CasADi's generated C
  of one call in a plain loop over rows (libm sincos bound);
* ``symfish lagrange``, ``… columns``, ``… scalar`` —
  ``Dynamics.inverse_dynamics_lagrange`` (CasADi AD of the Lagrangian) in the
  same kernels;
* ``symfish 1e+06 states``, ``state floor 1e+06 states`` — the default kernel on
  :data:`N_LONG` states (calls of ~10 ms: what the second thread gains once its
  start-up delay is small against the call);
* ``trig floor``, ``trig floor scalar`` — a function computing only sin/cos of
  ψ, q1…qn per state in the same kernels: no variant of that kernel can beat it;
  ``state floor`` (:func:`state_floor`, issue 22) also reads every entry of q, q̇, q̈;
* ``pin.rneaInParallel`` — Pinocchio's batched C++ RNEA on the model its URDF
  parser builds from symfish's URDF export (``ModelPool``),
  1 and 2 threads, on (nq, N) matrices; ``pin.rnea`` from a Python loop on a
  subset;
* ``adam`` — adam-robotics' CasADi SX functions built from symfish's URDF
  export of the same chain (:func:`symfish.interop.urdf.urdf_text`;
  free-flyer base restricted to x, y, yaw: its prismatic joints are broken in
  0.5.0), τ = M ν̇ + h, in the same C loop and as CasADi's own
  JIT-compiled ``map`` on ``DM`` inputs (conversion excluded).

``ratio_vs_pin`` is µs/state of the variant over ``pin.rneaInParallel`` with
the same thread count in the same run (< 1: faster). The ``threads`` line gives
each variant's 1-thread time over its 2-thread one (what the second core gains,
Pinocchio's and ours, in the same run); issue 22's target line also carries the
kernel-alone ratio RNEA / state floor (thread CPU time, from ``breakdown``). Agreement lines give the
worst relative error ``max|τ − τ_pin| / max|τ_pin|`` over 100 states.
Instruction counts of each inverse-dynamics function for n = 1…6 close.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np
from bench_common import chain_model, machine_info, state_floor, trig_floor

from symfish.compile.batch import BatchedFunction
from symfish.compile.build import build_dynamics
from symfish.compile.rnea import build_rnea
from symfish.interop.urdf import urdf_text
from symfish.model import FishModel, load_model
from symfish.reference.pinocchio import pinocchio_chain as reference_chain

__all__ = [
    "main",
    "chain_model",
    "pinocchio_chain",
    "urdf_text",
    "adam_inverse_dynamics",
    "trig_floor",
    "state_floor",
    "machine_info",
]

N_STATES = 100_000
#: the long calls: the default kernel and the state floor only (a Pinocchio call of 1e5 states
#: already lasts 40-90 ms; ours of 1e5 about 1 ms, which a second thread's start-up delay on a
#: shared machine, up to ~2 ms when another process holds the other core, can take whole)
N_LONG = 1_000_000
N_LOOP = 10_000
REPEATS = 30


def _emit(bench: str, **fields: object) -> None:
    print(json.dumps({"bench": bench, **fields}, sort_keys=True), flush=True)


# --- the same chain in Pinocchio and adam (both from symfish's URDF export) ----------------------


def pinocchio_chain(model: FishModel):
    """The rigid chain in Pinocchio: its URDF parser on symfish's URDF export (:mod:`symfish.reference.pinocchio`)."""
    return reference_chain(model)


def adam_inverse_dynamics(model: FishModel, folder: str) -> ca.Function:
    """adam's τ = M ν̇ + h on its free-flyer base, restricted to the planar (x, y, yaw) rows.

    The base is at ``(x, y, 0)`` with yaw ψ; in adam's mixed representation
    the base velocity is ``(ẋ, ẏ, 0, 0, 0, ψ̇)`` and its derivative ``(ẍ, ÿ, 0, 0, 0, ψ̈)``;
    the planar generalised forces are the wrench rows (f_x, f_y, n_z).
    """
    from adam.casadi import KinDynComputations

    path = Path(folder) / f"{model.name}.urdf"
    path.write_text(urdf_text(model))
    g = model.water.gravity_m_s2
    kd = KinDynComputations(str(path), [j.name for j in model.joints], gravity=np.array([0.0, 0.0, -g, 0.0, 0.0, 0.0]))
    nq = model.n_q
    q, dq, ddq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq), ca.SX.sym("ddq", nq)
    c, s = ca.cos(q[2]), ca.sin(q[2])
    H = ca.vertcat(
        ca.horzcat(c, -s, 0, q[0]), ca.horzcat(s, c, 0, q[1]), ca.horzcat(0, 0, 1, 0), ca.horzcat(0, 0, 0, 1)
    )

    def lift(x: ca.SX) -> ca.SX:
        return ca.vertcat(x[0], x[1], 0, 0, 0, x[2])

    joints = slice(3, nq)
    M = kd.mass_matrix(H, q[joints])
    h = kd.bias_force(H, q[joints], lift(dq), dq[joints])
    full = M @ ca.vertcat(lift(ddq), ddq[joints]) + h
    rows = [0, 1, 5] + list(range(6, 6 + model.n_joints))
    tau = ca.vertcat(*[full[r] for r in rows])
    return ca.Function("inverse_dynamics_adam", [q, dq, ddq], [tau], ["q", "dq", "ddq"], ["tau"])


# --- measurements ------------------------------------------------------------------------------

Job = tuple[Callable[[], object], int]  # one call, and how many states it evaluates


def _round_robin(jobs: dict[str, Job], repeats: int = REPEATS) -> dict[str, float]:
    """Minimum µs per state of each job, the jobs interleaved so they share the same noise."""
    best = dict.fromkeys(jobs, math.inf)
    for fn, _ in jobs.values():
        fn()  # warm up (thread pools, caches, pages)
    for _ in range(repeats):
        for name, (fn, _) in jobs.items():
            start = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - start)
    return {name: best[name] / jobs[name][1] * 1e6 for name in jobs}


def _states(nq: int, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, nq)), rng.normal(size=(n, nq)), rng.normal(size=(n, nq))


def _relative(ours: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(ours - ref)) / np.max(np.abs(ref)))


def _agreement(variants: dict[str, ca.Function], pm, q, dq, ddq) -> None:
    import pinocchio as pin

    data = pm.createData()
    states = list(zip(q[:100], dq[:100], ddq[:100], strict=True))
    ref = np.array([pin.rnea(pm, data, *x) for x in states])
    for name, f in variants.items():
        ours = np.array([np.array(f(*x)).ravel() for x in states])
        _emit("agreement", variant=name, peer="pin.rnea", states=100, max_rel_err=float(f"{_relative(ours, ref):.3g}"))


def _pin_jobs(pm, q, dq, ddq) -> dict[str, Job]:
    import pinocchio as pin

    n, qT, dqT, ddqT = len(q), q.T, dq.T, ddq.T  # (nq, N), column-major: one state per column
    tau = np.empty((pm.nv, n), order="F")
    jobs: dict[str, Job] = {}
    for threads in (1, 2):
        pool = pin.ModelPool(pm, threads)
        call = lambda p=pool, t=threads: pin.rneaInParallel(t, p, qT, dqT, ddqT, tau)  # noqa: E731
        jobs[f"pin.rneaInParallel/{threads}"] = (call, n)
    data, m = pm.createData(), N_LOOP

    def loop() -> list:
        return [pin.rnea(pm, data, q[k], dq[k], ddq[k]) for k in range(m)]

    jobs["pin.rnea python loop/1"] = (loop, m)
    return jobs


def _batched_jobs(variants: dict[str, ca.Function], q, dq, ddq) -> dict[str, Job]:
    """SIMD rows (the default), SIMD columns (with and without the transpose) and scalar rows."""
    cols = [np.ascontiguousarray(x.T) for x in (q, dq, ddq)]  # once, outside the timing
    jobs: dict[str, Job] = {}
    for name, f in variants.items():
        for threads in (1, 2):
            bf, tau = BatchedFunction(f, threads=threads), np.empty_like(q)
            assert bf.kernel == "simd", bf.fallback_reason
            jobs[f"{name}/{threads}"] = (lambda b=bf, t=tau: b(q, dq, ddq, out=[t]), len(q))
            bc, tc = BatchedFunction(f, threads=threads, layout="columns"), np.empty_like(cols[0])
            jobs[f"{name} columns/{threads}"] = (lambda b=bc, t=tc: b(*cols, out=[t]), len(q))
            bs = BatchedFunction(f, threads=threads, simd=False)
            jobs[f"{name} scalar/{threads}"] = (lambda b=bs, t=tau: b(q, dq, ddq, out=[t]), len(q))

        def transposed(b=bc, t=tc):
            return b(*[np.ascontiguousarray(x.T) for x in (q, dq, ddq)], out=[t])

        jobs[f"{name} columns incl. numpy transpose/2"] = (transposed, len(q))
    return jobs


def _long_jobs(variants: dict[str, ca.Function], nq: int) -> dict[str, Job]:
    """The default kernel (rows) on :data:`N_LONG` states, 1 and 2 threads."""
    q, dq, ddq = _states(nq, N_LONG, seed=1)
    jobs: dict[str, Job] = {}
    for name, f in variants.items():
        for threads in (1, 2):
            bf, tau = BatchedFunction(f, threads=threads), np.empty_like(q)
            jobs[f"{name} {N_LONG:.0e} states/{threads}"] = (lambda b=bf, t=tau: b(q, dq, ddq, out=[t]), N_LONG)
    return jobs


def _simd_agreement(variants: dict[str, ca.Function], pm, q, dq, ddq) -> None:
    """The SIMD kernel (rows layout) on 1000 states against ``pin.rnea``."""
    import pinocchio as pin

    data = pm.createData()
    ref = np.array([pin.rnea(pm, data, *x) for x in zip(q[:1000], dq[:1000], ddq[:1000], strict=True)])
    for name, f in variants.items():
        (tau,) = BatchedFunction(f, threads=1)(q[:1000], dq[:1000], ddq[:1000])
        _emit(
            "agreement",
            variant=f"{name} simd kernel",
            peer="pin.rnea",
            states=1000,
            max_rel_err=float(f"{_relative(tau, ref):.3g}"),
        )


def _breakdown(variants: dict[str, ca.Function], q, dq, ddq, repeats: int = REPEATS) -> dict[str, float]:
    """Where the default path's time goes, in thread CPU time (``time.thread_time``: others' load
    on the cores inflates it far less than wall time), 1 thread, interleaved, minimum of repeats.

    For each variant: the C kernel alone on rows and on columns (``BatchedFunction``'s compiled
    function called directly, no Python), and the whole 1-thread ``BatchedFunction`` call on rows.
    """
    cols = [np.ascontiguousarray(x.T) for x in (q, dq, ddq)]
    n, jobs = len(q), {}
    for name, f in variants.items():
        for layout, ins in (("rows", [q, dq, ddq]), ("columns", cols)):
            bf = BatchedFunction(f, threads=1, layout=layout)
            outs = [np.empty_like(ins[0])]
            in_p, out_p = bf._pointers(ins, bf.nnz_in, 0), bf._pointers(outs, bf.nnz_out, 0)  # its private call
            jobs[f"{name} kernel {layout}"] = (lambda b=bf, i=in_p, o=out_p: b._fn(i, o, 0, n, n), (ins, outs))
            if layout == "rows":
                jobs[f"{name} call rows"] = (lambda b=bf, o=outs: b(q, dq, ddq, out=o), None)
    best = dict.fromkeys(jobs, math.inf)
    for fn, _ in jobs.values():
        fn()
    for _ in range(repeats):
        for name, (fn, _) in jobs.items():
            start = time.thread_time()
            fn()
            best[name] = min(best[name], time.thread_time() - start)
    return {name: t / n * 1e6 for name, t in best.items()}


def _casadi_map_jit(f: ca.Function, q, dq, ddq) -> Job:
    """CasADi's own route: a JIT-compiled serial ``map`` over DM inputs (conversion excluded)."""
    n = len(q)
    mapped = f.map(n)
    Q, DQ, DDQ = (ca.MX.sym(s, f.size1_in(0), n) for s in ("Q", "DQ", "DDQ"))
    jit = ca.Function(
        f"{f.name()}_map",
        [Q, DQ, DDQ],
        [mapped(Q, DQ, DDQ)],
        {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O3", "-march=native"]}},
    )
    args = [ca.DM(x.T) for x in (q, dq, ddq)]
    return (lambda: jit(*args), n)


def _instruction_counts(folder: str, adam: bool) -> None:
    for n in range(1, 7):
        model = chain_model(n)
        dyn = {w: build_dynamics(model, w) for w in (False, True)}
        lagrangian = {w: d.inverse_dynamics_lagrange for w, d in dyn.items()}
        row: dict[str, object] = {
            "joints": n,
            "water": False,
            "symfish_inverse_dynamics": dyn[False].inverse_dynamics.n_instructions(),
            "symfish_lagrangian_ad": lagrangian[False].n_instructions(),
            "symfish_rnea": build_rnea(model, False).n_instructions(),
            "symfish_rnea_water_on": build_rnea(model, True).n_instructions(),
            "symfish_lagrangian_ad_water_on": lagrangian[True].n_instructions(),
        }
        if adam:
            row["adam"] = adam_inverse_dynamics(model, folder).n_instructions()
        _emit("instructions", **row)


def _have(module: str) -> bool:
    try:
        __import__(module)
    except ImportError as exc:
        _emit("skipped", module=module, reason=str(exc))
        return False
    return True


def main() -> None:
    """Run every measurement and print JSON lines."""
    machine = machine_info()
    _emit("machine", **machine)
    model = load_model("paper_fish")
    dyn = build_dynamics(model, water=False)
    q, dq, ddq = _states(model.n_q, N_STATES)
    variants = {"symfish": dyn.inverse_dynamics, "symfish lagrange": dyn.inverse_dynamics_lagrange}
    have_pin, have_adam = _have("pinocchio"), _have("adam.casadi")
    with tempfile.TemporaryDirectory() as folder:
        if have_adam:
            variants["adam"] = adam_inverse_dynamics(model, folder)
        floors = {"trig floor": trig_floor(model), "state floor": state_floor(model)}
        jobs = _batched_jobs({**variants, **floors}, q, dq, ddq)
        jobs.update(_long_jobs({"symfish": variants["symfish"], "state floor": floors["state floor"]}, model.n_q))
        for name in ("symfish", "adam"):
            if name in variants:
                jobs[f"{name} casadi jit map/1"] = _casadi_map_jit(variants[name], q, dq, ddq)
        if have_pin:
            pm = pinocchio_chain(model)
            _agreement(variants, pm, q, dq, ddq)
            _simd_agreement(variants, pm, q, dq, ddq)
            jobs.update(_pin_jobs(pm, q, dq, ddq))
        times = _round_robin(jobs)
        cpu = _breakdown({"symfish": variants["symfish"], "state floor": floors["state floor"]}, q, dq, ddq)
        _emit("breakdown", **_breakdown_row(cpu), load_average_1min=round(os.getloadavg()[0], 2))
        for key, us in times.items():
            name, threads = key.rsplit("/", 1)
            row = {
                "variant": name,
                "threads": int(threads),
                "us_per_state": round(us, 4),
                "states": jobs[key][1],
                "model": model.name,
                "water": False,
            }
            peer = times.get(f"pin.rneaInParallel/{threads}")
            if peer and not name.startswith("pin.rneaInParallel"):
                row.update(
                    peer="pin.rneaInParallel", peer_us_per_state=round(peer, 4), ratio_vs_pin=round(us / peer, 4)
                )
            _emit("batched_inverse_dynamics", **row)
        _emit(
            "target",
            name="batched inverse dynamics <= 0.05 us/state and >= 10x faster than rneaInParallel",
            **_target(times),
        )
        load = {"load_average_1min_start": machine.get("load_average_1min"), "nproc": machine.get("nproc")}
        _emit("threads", **_scaling(times), load_average_1min=round(os.getloadavg()[0], 2))
        _emit(
            "target",
            name="issue 22: >= 30x rneaInParallel (2 threads each, quiet), <= 1.3x the state floor",
            **_floor(times, load),
            ratio_kernel_vs_state_floor_rows=round(cpu["symfish kernel rows"] / cpu["state floor kernel rows"], 3),
        )
        _instruction_counts(folder, have_adam)


def _breakdown_row(cpu: dict[str, float]) -> dict[str, object]:
    """The breakdown line: thread CPU µs/state of each piece and the differences that matter."""
    row: dict[str, object] = {"unit": "thread CPU us/state, 1 thread", "states": N_STATES}
    row.update({k.replace(" ", "_"): round(v, 4) for k, v in cpu.items()})
    ours, floor = cpu["symfish kernel rows"], cpu["state floor kernel rows"]
    row.update(
        transposition_symfish=round(ours - cpu["symfish kernel columns"], 4),  # rows' block transposes
        transposition_state_floor=round(floor - cpu["state floor kernel columns"], 4),
        arithmetic_over_state_floor=round(cpu["symfish kernel columns"] - cpu["state floor kernel columns"], 4),
        python_call_us_per_call=round((cpu["symfish call rows"] - ours) * N_STATES, 1),  # checks, ctypes
        ratio_kernel_vs_state_floor_rows=round(ours / floor, 3),
        ratio_kernel_vs_state_floor_columns=round(cpu["symfish kernel columns"] / cpu["state floor kernel columns"], 3),
    )
    return row


def _scaling(times: dict[str, float]) -> dict[str, object]:
    """What the second thread gains (µs/state on 1 thread over 2) for each variant run on both, this run."""
    row: dict[str, object] = {"unit": "us/state 1 thread / 2 threads, wall"}
    for key in times:
        name, threads = key.rsplit("/", 1)
        if threads == "1" and f"{name}/2" in times:
            row[name.replace(" ", "_").replace(".", "_")] = round(times[key] / times[f"{name}/2"], 2)
    return row


def _floor(times: dict[str, float], load: dict[str, object]) -> dict[str, object]:
    """Issue 22's target: the default path against Pinocchio on 2 threads and against the state floor.

    The issue asks for quiet cores: ``quiet`` says whether the 1-minute load average at the start
    was below 1. Others' work on the 2 cores moves every 2-thread figure, Pinocchio's most
    (``rneaInParallel`` on 2 threads 0.73 µs/state at load 0.4, 0.8-2.2 at load 3-7 on
    2026-12-24); ``met`` is computed either way, so read it with ``quiet``.
    """
    ours, floor = times["symfish/2"], min(times["state floor/1"], times["state floor/2"])
    out = {"default_2_threads_us_per_state": round(ours, 4), "state_floor_us_per_state": round(floor, 4)}
    out["ratio_default_vs_state_floor"] = round(min(times["symfish/1"], ours) / floor, 3)
    pin = times.get("pin.rneaInParallel/2")
    if pin:
        out.update(pin_2_threads_us_per_state=round(pin, 4), speedup_2_threads=round(pin / ours, 1))
    out["met"] = bool(pin and pin / ours >= 30 and out["ratio_default_vs_state_floor"] <= 1.3)
    start = load.get("load_average_1min_start")
    out.update(load_average_1min_start=start, quiet=bool(start is not None and start < 1.0))
    return out


def _target(times: dict[str, float]) -> dict[str, object]:
    """The Target for the default user path (``Dynamics.inverse_dynamics``, rows) and the best."""
    default = min(v for k, v in times.items() if k.split("/")[0] == "symfish")
    shipped = [k for k in times if k.startswith("symfish") and "jit map" not in k and " states" not in k]  # 1e5 states
    best_key = min(shipped, key=times.__getitem__)
    floor = min(v for k, v in times.items() if k.split("/")[0] == "trig floor")
    pins = [v for k, v in times.items() if k.startswith("pin.rneaInParallel")]
    out: dict[str, object] = {
        "default_us_per_state": round(default, 4),
        "best_variant": best_key,
        "best_us_per_state": round(times[best_key], 4),
        "trig_floor_us_per_state": round(floor, 4),
    }
    if pins:
        pin_best = min(pins)
        out.update(
            best_pin_us_per_state=round(pin_best, 4),
            default_speedup=round(pin_best / default, 1),
            best_speedup=round(pin_best / times[best_key], 1),
            met=bool(default <= 0.05 and pin_best / default >= 10),
            met_by_best=bool(times[best_key] <= 0.05 and pin_best / times[best_key] >= 10),
        )
    else:
        out["met"] = bool(default <= 0.05)
    return out


if __name__ == "__main__":
    main()
