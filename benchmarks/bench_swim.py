"""Benchmark: compiled free swimming vs MuJoCo's rollout, and the ORE sweep.

Prints one JSON line per measurement (``bench`` names it). Times are the
minimum over repeats (the 2 cores are shared), compile times are measured
with a fresh ``SYMFISH_CACHE`` so they are cold. Every row's ``machine`` names the architecture,
the cores and the CPU's widest vector set (:data:`MACHINE`): the swims' ratios to their peer
differ between AVX2 and AVX-512 hosts.

* ``swim_60s`` — 60 s of the paper fish and of ``fish_4link`` at a 1 ms
  bound (both get RK4 at 1 ms from :func:`symfish.swim.step_choice.choose_step`,
  60 000 steps), Lighthill-quadratic gait at 1.1 Hz, 0.1 L tail amplitude,
  outputs at 100 Hz, rolled out in 2000-sample chunks; ``prescribed`` joints
  and ``torque`` (servo-driven) modes; ``choose_s`` the one-off step choice
  (Jacobians at 17 states); target ≤ 0.08 s (paper fish) and ≥ 5× faster
  than MuJoCo;
* ``mujoco_rollout_60s`` — the same fish, same joint motion through position
  actuators, MuJoCo 4 ``rollout`` at 1 ms, legacy inertia-box fluid model; its
  ``PEER_ROUNDS`` runs alternate with 3 of our swims each (:func:`peer_interleaved`),
  and ``speedup_symfish_vs_mujoco`` is the peer's best over ours (``symfish_wall_s``,
  the swim row's best of 7 included) from the same spells of the machine; issue 22's
  floor ≥ 15× (``paper_fish_3d`` helical: ≥ 10×);
* ``swim3d_60s`` — 60 s of ``paper_fish_3d`` on its 6-DOF base at a 1 ms
  bound (RK4 at 1 ms chosen), both modes, a travelling wave on its two yaw
  joints (0.3 and 0.45 rad, 1.1 Hz, 1.2 rad apart) and a 0.1 rad pitch beat
  on the head-body pitch joint (:func:`motion_3d`), outputs at 100 Hz;
  target ≤ 0.2 s and ≥ 5× faster than ``mujoco_rollout_3d_60s`` — MuJoCo's
  ``rollout`` of the same fish on a free joint with the same joint motion;
  ``wave="hand"`` that wave, ``wave="helical"`` the registered right-handed
  ``helical`` family through the swims' chord fit (every joint moves);
  the peer's row also has ``speedup_torque_vs_mujoco``: the torque (servo-driven) swim's best
  of 3 after each MuJoCo run against the same peer (MuJoCo drives the joints through position
  actuators, as servos); the benchmarks page proposes ≥ 10/1.2 = 8.3× on the helical wave in
  place of the ratio's floor;
* ``swim3d_torque_ratio`` — the same two swims' torque / prescribed ratio by thread CPU
  time, best of 9 alternated in one process (:func:`torque_ratio`); issue 22's floor ≤ 1.2;
  each swim's joint ranges (``prescribed_joint_range_deg``, ``torque_joint_range_deg``). The hand
  wave holds the tail pitch joint at zero: the prescribed swim folds that constant joint, the torque
  swim drives it as a servo that the water's loads deflect, so ``wave="hand_pitched"`` adds the
  ratio of the same wave with that joint beating (``HAND_TAIL_PITCH``, with the tail yaw), where
  both swims move every joint;
* ``ore`` — 25×25 and 50×50 grids (TBF 0–2.8 Hz × λ 1.2–2.2 L) of 10 s
  servo-driven swims at a 10 ms step bound (the chosen step is reported:
  ROS34PW2 at 10 ms for the paper fish, 7.1 ms for ``fish_4link``), on the local
  executor (all cores); target ≤ 5 s for the paper fish's 50×50.
* ``property`` (only with ``--property N``) — N random planar fish (2–6
  joints, 0.01–2 kg, 0.02–0.3 m, spans 0.01–0.2 m) × every wave family, 10 s
  default swims against their half-step runs (tests/swim/test_property_swim.py
  runs 4 such cases): worst relative disagreement in distance, methods used.

* ``swim_layout`` (only with ``--layout``) — the paper fish's compiled 60 s swim called
  straight from C with its work array at ``w`` (bytes past a page boundary, every 64 by
  default) and the C stack moved down by ``stack`` bytes, the configurations in random
  order, ``LAYOUT_PASSES`` passes, thread CPU per call; a row per stack offset (the fastest
  and slowest configuration's best µs/step) and a summary. Tells a layout effect (a
  configuration slow in every pass) from the machine's own slow spells (every
  configuration slow at once).

``--3d`` runs only the 6-DOF case and its peer (``--helical``: only its helical rows);
``--no-ore`` skips the sweeps.

* ``swim3d_processes`` (only with ``--3d`` or ``--helical`` and ``--processes N``) — the same
  6-DOF rows from N fresh processes, one after another, each compiling into its own cache (so
  each loads its libraries anew: where their code lands moves the swims' speed by up to a third,
  benchmarks/README), every child's rows passed on, then per wave the N torque ÷ prescribed
  ratios and speed-ups over MuJoCo with their medians (``median_ratio``, ``median_speedup``)
  against issue 22's floors.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-")

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402
from bench_common import vector_isa  # noqa: E402

from symfish.compile.build import build_dynamics  # noqa: E402
from symfish.model import load_model  # noqa: E402
from symfish.studies.ore import SweepSpec, run_sweep  # noqa: E402
from symfish.swim.compose import compose_swim  # noqa: E402
from symfish.swim.fish import SwimWave, build_fish, wave_params  # noqa: E402
from symfish.swim.motion import chord_joint_motion, ramped, wave_joint_motion  # noqa: E402
from symfish.swim.simulate import CHUNK_SAMPLES, build_integrator, simulate  # noqa: E402
from symfish.swim.spec import SwimSpec  # noqa: E402
from symfish.swim.step_choice import choose_step  # noqa: E402
from symfish.waves import wave_for  # noqa: E402

#: the tail pitch joint's beat (rad) of ``swim3d_torque_ratio``'s ``hand_pitched`` row (:func:`motion_3d`)
HAND_TAIL_PITCH = 0.05
#: MuJoCo rollouts per peer row, each followed by 3 of our swims (:func:`peer_interleaved`)
PEER_ROUNDS = 5


#: every row's ``machine``: architecture, cores and the widest vector set (bench_common.vector_isa)
MACHINE = f"{platform.machine()} {os.cpu_count()} cores {vector_isa()}"


def emit(**kw: object) -> None:
    print(json.dumps({"machine": MACHINE, **kw}), flush=True)


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def peer_interleaved(
    peer, system, p: np.ndarray, ours_s: float, rounds: int = PEER_ROUNDS, also=None
) -> tuple[list, float, float | None]:
    """``rounds`` runs of ``peer()`` (a MuJoCo rollout), each followed by the best of 3 of our
    60 s swim of ``system``: both see the same spells of this shared machine (the cores' speed
    drifts by up to 1.5x for seconds at a time, whatever runs), so their ratio does too. The
    peer's results and our best wall (s), ``ours_s`` (the swim row's own best) included; with
    ``also`` (another system), the best of 3 of its swim after each run too, and its best wall."""
    runs, ours, other = [], [ours_s], []
    for _ in range(rounds):
        runs.append(peer())
        ours.append(best(lambda: simulate(system, p, 60.0), 3))
        if also is not None:
            other.append(best(lambda: simulate(also, p, 60.0), 3))
    return runs, min(ours), (min(other) if other else None)


def timed_swim(system, p: np.ndarray, build_s: float) -> tuple[object, float, dict]:  # noqa: ANN001 - a SwimSystem
    """A 60 s swim of ``system`` at a 1 ms bound: the chosen step, the cold compile, the best of 7
    rollouts; the result, the best wall (s) and the JSON fields every swim row has."""
    t0 = time.perf_counter()
    choice = choose_step(system, system.params(p), 1e-3, 0.01)
    choose_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    build_integrator(system, CHUNK_SAMPLES * 0.01, choice.dt_s, 0.01)
    compile_s = time.perf_counter() - t0
    r = simulate(system, p, 60.0)
    wall = best(lambda: simulate(system, p, 60.0), 7)
    steps = round(60.0 / r.meta["dt_s"])
    return (
        r,
        wall,
        {
            "method": r.meta["method"],
            "dt_s": r.meta["dt_s"],
            "steps": steps,
            "wall_s": round(wall, 4),
            "us_per_step": round(wall / steps * 1e6, 3),
            "build_s": round(build_s, 3),
            "choose_s": round(choose_s, 3),
            "cold_compile_s": round(compile_s, 3),
            "stiffness_per_s": round(choice.stiffness_per_s, 1),
        },
    )


def bench_swims(model: str) -> tuple[float, object]:
    """``swim_60s`` of ``model`` (module docstring); the prescribed swim's best wall (s) and its system."""
    walls, systems = {}, {}
    for mode in ("prescribed", "torque"):
        t0 = time.perf_counter()
        fish = build_fish(model, "lh-quadratic", mode=mode)
        p = wave_params(fish.model, SwimWave("lh-quadratic", f_hz=1.1, tail_amplitude_L=0.1))
        build_s = time.perf_counter() - t0
        r, walls[mode], fields = timed_swim(fish.system, p, build_s)
        systems[mode] = fish.system
        emit(
            bench="swim_60s",
            model=model,
            mode=mode,
            **fields,
            target_s=0.08 if model == "paper_fish" else None,
            mean_speed_m_s=round(float(r.mean_velocity(30.0)[0]), 4),
        )
    return walls["prescribed"], systems["prescribed"]


def bench_mujoco(symfish_wall: float, system) -> None:  # noqa: ANN001 - a SwimSystem
    """``mujoco_rollout_60s`` against the paper fish's prescribed ``system`` (its best wall
    ``symfish_wall`` s so far)."""
    try:
        from symfish.reference.mujoco import mujoco_swim
    except ImportError:
        emit(bench="mujoco_rollout_60s", skipped="mujoco not installed")
        return
    fish = build_fish("paper_fish", "lh-quadratic", mode="prescribed")
    p = wave_params(fish.model, SwimWave("lh-quadratic", f_hz=1.1, tail_amplitude_L=0.1))
    motion = ramped(chord_joint_motion(fish.model, fish.family), 0.5)
    runs, ours, _ = peer_interleaved(lambda: mujoco_swim(fish.model, motion, p, 60.0), system, p, symfish_wall)
    wall = min(r.wall_s for r in runs)
    emit(
        bench="mujoco_rollout_60s",
        steps=60000,
        wall_s=round(wall, 4),
        us_per_step=round(wall / 60000 * 1e6, 3),
        fluid_model=runs[0].fluid_model,
        mean_speed_m_s=round(float(runs[0].mean_velocity[0]), 5),
        rounds=len(runs),
        symfish_wall_s=round(ours, 4),
        speedup_symfish_vs_mujoco=round(wall / ours, 2),
        target_speedup=15.0,
    )


def motion_3d(tail_pitch: float = 0.0) -> ca.Function:
    """paper_fish_3d's joints (head_yaw, body_pitch, tail_yaw, tail_pitch) (rad), ramped over 0.5 s;
    parameters (yaw amplitude rad, f Hz). ``tail_pitch``: the tail pitch joint's amplitude (rad),
    beating with the tail yaw; 0 holds it at exactly zero, a constant the prescribed swim folds."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 2)
    w = 2 * np.pi * p[1] * t
    q = ca.vertcat(p[0] * ca.sin(w), 0.1 * ca.sin(w), 1.5 * p[0] * ca.sin(w - 1.2), tail_pitch * ca.sin(w - 1.2))
    dq = ca.jtimes(q, t, ca.DM(1))
    return ramped(
        ca.Function("joint_motion", [t, p], [q, dq, ca.jtimes(dq, t, ca.DM(1))], ["t", "p"], ["q", "dq", "ddq"]), 0.5
    )


def helical_motion(model) -> tuple[ca.Function, np.ndarray]:  # noqa: ANN001
    """paper_fish_3d's joints on the bundled right-handed ``helical`` wave (the swims' chord fit), ramped."""
    wave = wave_for(model.body_length_m, "helical", {"handedness": 1.0})
    return ramped(wave_joint_motion(model, "helical"), 0.5), wave.p


def bench_swims_3d(wave: str = "hand") -> float:
    """``swim3d_60s`` (module docstring); returns the prescribed wall (s).

    ``wave="hand"``: :func:`motion_3d`; ``"helical"``: the registered helical family.
    """
    model = load_model("paper_fish_3d")
    dyn = build_dynamics(model)
    motion, p = motion_3d(), np.array([0.3, 1.1])
    if wave == "helical":
        motion, p = helical_motion(model)
    walls, systems = {}, {}
    for mode in ("prescribed", "torque"):
        t0 = time.perf_counter()
        system = systems[mode] = compose_swim(SwimSpec(model, dyn, motion, mode=mode))
        build_s = time.perf_counter() - t0
        r, walls[mode], fields = timed_swim(system, p, build_s)
        emit(
            bench="swim3d_60s",
            model=model.name,
            wave=wave,
            mode=mode,
            **fields,
            target_s=0.2,
            mean_velocity_m_s=[round(float(v), 4) for v in r.mean_velocity(30.0)],
            pitch_roll_range_deg=[round(float(np.degrees(np.ptp(r.q[:, k]))), 2) for k in (4, 5)],
        )
    torque_ratio(systems, p, wave)
    if wave == "hand":  # the same wave with its tail pitch joint beating: every joint moves in both swims
        beat = motion_3d(tail_pitch=HAND_TAIL_PITCH)
        pitched = {mode: compose_swim(SwimSpec(model, dyn, beat, mode=mode)) for mode in systems}
        for system in pitched.values():
            simulate(system, p, 60.0)  # compiled before the timing
        torque_ratio(pitched, p, "hand_pitched")
    try:
        from symfish.reference.mujoco import mujoco_swim
    except ImportError:
        emit(bench="mujoco_rollout_3d_60s", skipped="mujoco not installed")
        return walls["prescribed"]
    runs, ours, torque = peer_interleaved(
        lambda: mujoco_swim(model, motion, p, 60.0, base="6dof"),
        systems["prescribed"],
        p,
        walls["prescribed"],
        also=systems["torque"],
    )
    torque = min(torque, walls["torque"])
    wall = min(r.wall_s for r in runs)
    emit(
        bench="mujoco_rollout_3d_60s",
        model=model.name,
        wave=wave,
        steps=60000,
        wall_s=round(wall, 4),
        us_per_step=round(wall / 60000 * 1e6, 3),
        fluid_model=runs[0].fluid_model,
        mean_velocity_m_s=[round(float(v), 5) for v in runs[0].mean_velocity],
        rounds=len(runs),
        symfish_wall_s=round(ours, 4),
        speedup_symfish_vs_mujoco=round(wall / ours, 2),
        target_speedup=10.0 if wave == "helical" else 5.0,
        torque_wall_s=round(torque, 4),
        speedup_torque_vs_mujoco=round(wall / torque, 2),
    )
    return walls["prescribed"]


def torque_ratio(systems: dict, p: np.ndarray, wave: str, repeats: int = 9) -> None:
    """``swim3d_torque_ratio``: the torque swim's 60 s over the prescribed one's, each the best
    thread CPU time of ``repeats`` compiled rollouts, the two modes alternated in this process (the
    2 cores are shared: another process's load lengthens wall time, not this thread's CPU, and
    both modes see the same spells); issue 22's floor ≤ 1.2."""
    cpu: dict[str, list[float]] = {mode: [] for mode in systems}
    last = {}
    load = os.getloadavg()[0]
    for _ in range(repeats):
        for mode, system in systems.items():
            t0 = time.thread_time()
            last[mode] = simulate(system, p, 60.0)
            cpu[mode].append(time.thread_time() - t0)
    low = {mode: min(v) for mode, v in cpu.items()}
    ranges = {
        mode: [round(float(np.degrees(np.ptp(r.q[:, k]))), 3) for k in range(6, r.q.shape[1])]
        for mode, r in last.items()
    }
    emit(
        bench="swim3d_torque_ratio",
        model=systems["torque"].model_name,
        wave=wave,
        repeats=repeats,
        prescribed_cpu_s=round(low["prescribed"], 4),
        torque_cpu_s=round(low["torque"], 4),
        ratio=round(low["torque"] / low["prescribed"], 3),
        median_ratio=round(float(np.median(cpu["torque"]) / np.median(cpu["prescribed"])), 3),
        target_ratio=1.2,
        prescribed_joint_range_deg=ranges["prescribed"],
        torque_joint_range_deg=ranges["torque"],
        load_start=round(load, 2),
        load_end=round(os.getloadavg()[0], 2),
    )


#: passes over the configurations of ``--layout`` (each in a new random order)
LAYOUT_PASSES = 4

_LAYOUT_SHIM = r"""
#include <alloca.h>
#include <time.h>
typedef int (*kernel)(const double**, double**, long long*, double*, int);
/* best thread CPU time (s) of `reps` calls of f with its stack `down` bytes lower */
double call_shifted(void* f, const double** arg, double** res, double* w, int down, int reps) {
  volatile char* pad = alloca(down + 64);
  pad[0] = 0;
  double best = 1e30;
  for (int r = 0; r < reps; r++) {
    struct timespec a, b;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    ((kernel)f)(arg, res, 0, w, 0);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
    double t = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
    if (t < best) best = t;
  }
  return best;
}
"""


def bench_layout(step: int = 64, stacks: tuple[int, ...] = (0, 1024, 2048, 3072)) -> None:
    """``swim_layout`` (module docstring): the kernel's speed against where its memory lies."""
    import ctypes
    import random

    from symfish.compile.cache import build_library
    from symfish.swim.compiled import compile_c

    fish = build_fish("paper_fish", "lh-quadratic", mode="prescribed")
    system = fish.system
    p = system.params(wave_params(fish.model, SwimWave("lh-quadratic", f_hz=1.1, tail_amplitude_L=0.1)))
    choice = choose_step(system, p, 1e-3, 0.01)
    K = choice.per_sample
    swim = build_integrator(system, CHUNK_SAMPLES * K * choice.dt_s, choice.dt_s, K * choice.dt_s, compiled=False)
    fn, library = compile_c(swim)
    kernel = ctypes.cast(ctypes.CDLL(str(library)).swim, ctypes.c_void_p)
    shim = ctypes.CDLL(str(build_library(_LAYOUT_SHIM, "layout_shim", ("-O2", "-fPIC", "-shared"))))
    shim.call_shifted.restype = ctypes.c_double
    shim.call_shifted.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int, ctypes.c_int]
    x0 = np.asarray(system.functions["initial"](np.zeros(system.n_base), p), dtype=float).ravel()
    pv = np.asarray(p, dtype=float).ravel()
    y, x_end = np.empty(fn.nnz_out(0)), np.empty(fn.nnz_out(1))
    arg = (ctypes.c_void_p * fn.sz_arg())(x0.ctypes.data, pv.ctypes.data)
    res = (ctypes.c_void_p * fn.sz_res())(y.ctypes.data, x_end.ctypes.data)
    work = np.zeros(fn.sz_w() + 1024)
    page = (work.ctypes.data + 4095) // 4096 * 4096
    steps = CHUNK_SAMPLES * K
    configs = [(w, st) for w in range(0, 4096, step) for st in stacks]
    times: dict[tuple[int, int], list[float]] = {c: [] for c in configs}
    first = None
    load = os.getloadavg()[0]
    for _ in range(LAYOUT_PASSES):
        random.shuffle(configs)
        for w, st in configs:
            t = shim.call_shifted(kernel, arg, res, page + w, st, 2)
            times[(w, st)].append(t / steps * 1e6)
            first = y.copy() if first is None else first
            if not np.array_equal(y, first):
                raise AssertionError(f"the swim's samples changed with its memory at w={w}, stack={st}")
    low = {c: min(v) for c, v in times.items()}
    median = float(np.median(list(low.values())))
    for st in stacks:
        row = {w: low[(w, s)] for (w, s) in low if s == st}
        emit(
            bench="swim_layout",
            model="paper_fish",
            stack_down_bytes=st,
            w_offsets=f"0-{4096 - step} step {step}",
            fastest_us_per_step=round(min(row.values()), 3),
            slowest_us_per_step=round(max(row.values()), 3),
            slowest_w_offset=max(row, key=row.get),
        )
    slow = {f"{w}/{s}": [round(t, 3) for t in times[(w, s)]] for (w, s), v in low.items() if v > 1.15 * median}
    emit(
        bench="swim_layout_summary",
        configurations=len(low),
        passes=LAYOUT_PASSES,
        median_best_us_per_step=round(median, 3),
        slow_in_every_pass=slow,
        samples_identical=True,
        load_start=round(load, 2),
        load_end=round(os.getloadavg()[0], 2),
    )


def bench_ore(model: str) -> None:
    fish = build_fish(model, "lh-quadratic", mode="torque")
    del fish
    spec = SweepSpec(model=model)
    for n in (25, 50):
        f, lam = np.linspace(0.0, 2.8, n), np.linspace(1.2, 2.2, n)
        t0 = time.perf_counter()
        s = run_sweep(f, lam, spec=spec)
        total = time.perf_counter() - t0
        fp, lp, up = s.peak()
        emit(
            bench="ore",
            model=model,
            grid=f"{n}x{n}",
            swims=n * n,
            swim_s=10.0,
            dt_bound_s=spec.dt_s,
            method=s.meta["method"],
            dt_s=round(s.meta["dt_s"], 6),
            sweep_wall_s=round(s.meta["wall_s"], 3),
            total_with_setup_s=round(total, 3),
            us_per_swim=round(s.meta["wall_s"] / (n * n) * 1e6, 1),
            executor=s.meta["executor"],
            peak_speed_m_s=round(up, 4),
            peak_f_hz=round(fp, 3),
            peak_wavelength_L=round(lp, 3),
            target_s=5.0 if n == 50 and model == "paper_fish" else None,
        )


def bench_property(n_models: int) -> None:
    """Random fish × every family against their half-step runs (module docstring)."""
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "swim"))
    from hypothesis import HealthCheck, given, settings
    from test_property_swim import FAMILIES, converged_swim, fish_and_family

    rows: list[dict] = []

    @settings(max_examples=n_models, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(fish_and_family())
    def one(case):
        model, _ = case
        worst, methods, t0 = 0.0, set(), time.perf_counter()
        for fam in FAMILIES:
            err, dist, method = converged_swim(model, fam)
            worst = max(worst, err / max(dist, 1e-9))
            methods.add(method)
        rows.append(
            {
                "joints": model.n_joints,
                "mass_kg": round(model.total_mass_kg, 3),
                "length_m": round(model.body_length_m, 3),
                "worst_rel": worst,
                "methods": sorted(methods),
                "wall_s": round(time.perf_counter() - t0, 1),
            }
        )
        emit(bench="property", **rows[-1])

    one()
    emit(
        bench="property_summary",
        models=len(rows),
        families=len(FAMILIES),
        swims=2 * len(rows) * len(FAMILIES),
        worst_rel=max(r["worst_rel"] for r in rows) if rows else None,
    )


def bench_processes(n: int, args: list[str]) -> None:
    """``swim3d_processes`` (module docstring): this script with ``args`` in ``n`` fresh processes."""
    rows = []
    for _ in range(n):
        done = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True, check=True)
        for line in done.stdout.splitlines():
            print(line, flush=True)
            rows.append(json.loads(line))
    for wave in sorted({r["wave"] for r in rows if r["bench"] == "swim3d_torque_ratio"}):
        ratios = [r["ratio"] for r in rows if r["bench"] == "swim3d_torque_ratio" and r["wave"] == wave]
        peer = [r for r in rows if r["bench"] == "mujoco_rollout_3d_60s" and r["wave"] == wave]
        speedups = [r["speedup_symfish_vs_mujoco"] for r in peer if "speedup_symfish_vs_mujoco" in r]
        torque = [r["speedup_torque_vs_mujoco"] for r in peer if "speedup_torque_vs_mujoco" in r]
        emit(
            bench="swim3d_processes",
            model="paper_fish_3d",
            wave=wave,
            processes=n,
            ratios=ratios,
            median_ratio=round(float(np.median(ratios)), 3),
            target_ratio=1.2,
            speedups=speedups,
            median_speedup=round(float(np.median(speedups)), 2) if speedups else None,
            target_speedup=10.0 if wave == "helical" else 5.0,
            torque_speedups=torque,
            median_torque_speedup=round(float(np.median(torque)), 2) if torque else None,
        )


if __name__ == "__main__":
    if {"-h", "--help"} & set(sys.argv):
        print(__doc__)
        sys.exit(0)
    if "--property" in sys.argv:
        bench_property(int(sys.argv[sys.argv.index("--property") + 1]))
        sys.exit(0)
    if "--layout" in sys.argv:
        bench_layout()
        sys.exit(0)
    if ("--3d" in sys.argv or "--helical" in sys.argv) and "--processes" in sys.argv:
        at = sys.argv.index("--processes")
        bench_processes(int(sys.argv[at + 1]), sys.argv[1:at] + sys.argv[at + 2 :])
        sys.exit(0)
    if "--3d" in sys.argv or "--helical" in sys.argv:
        if "--helical" not in sys.argv:
            bench_swims_3d()
        bench_swims_3d("helical")
        sys.exit(0)
    wall, system = bench_swims("paper_fish")
    bench_mujoco(wall, system)
    bench_swims_3d()
    bench_swims_3d("helical")
    if "--no-ore" in sys.argv:
        sys.exit(0)
    bench_swims("fish_4link")
    bench_ore("paper_fish")
    bench_ore("fish_4link")
