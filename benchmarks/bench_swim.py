"""Benchmark: compiled free swimming vs MuJoCo's rollout, and the ORE sweep.

Prints one JSON line per measurement (``bench`` names it). Times are the
minimum over repeats (the 2 cores are shared), compile times are measured
with a fresh ``SYMFISH_CACHE`` so they are cold.

* ``swim_60s`` — 60 s of the paper fish at a 1 ms RK4 step (60 000 steps),
  Lighthill-quadratic gait at 1.1 Hz, 0.1 L tail amplitude, outputs at
  100 Hz; ``prescribed`` joints and ``torque`` (servo-driven) modes; target
  ≤ 0.08 s and ≥ 5× faster than MuJoCo;
* ``mujoco_rollout_60s`` — the same fish, same joint motion through position
  actuators, MuJoCo 4 ``rollout`` at 1 ms, legacy inertia-box fluid model;
* ``ore`` — 25×25 and 50×50 grids (TBF 0–2.8 Hz × λ 1.2–2.2 L) of 10 s
  servo-driven swims at a 10 ms step, on the local executor (all cores);
  target ≤ 5 s for 50×50, cost linear in grid size.
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time

os.environ["SYMFISH_CACHE"] = tempfile.mkdtemp(prefix="symfish-bench-")

import numpy as np  # noqa: E402

from symfish.swim.fish import SwimWave, build_fish, wave_params  # noqa: E402
from symfish.swim.motion import chord_joint_motion, ramped  # noqa: E402
from symfish.swim.ore import run_sweep  # noqa: E402
from symfish.swim.simulate import build_integrator, simulate  # noqa: E402


def emit(**kw: object) -> None:
    print(json.dumps({"machine": f"{platform.machine()} {os.cpu_count()} cores", **kw}), flush=True)


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_swims() -> float:
    walls = {}
    for mode in ("prescribed", "torque"):
        t0 = time.perf_counter()
        fish = build_fish("paper_fish", "lh-quadratic", mode=mode)
        p = wave_params(fish.model, SwimWave(f_hz=1.1))
        build_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        build_integrator(fish.system, 60.0, 1e-3, 0.01)
        compile_s = time.perf_counter() - t0
        r = simulate(fish.system, p, 60.0)
        wall = best(lambda fish=fish, p=p: simulate(fish.system, p, 60.0), 7)
        walls[mode] = wall
        emit(bench="swim_60s", mode=mode, steps=60000, wall_s=round(wall, 4),
             us_per_step=round(wall / 60000 * 1e6, 3), build_s=round(build_s, 3),
             cold_compile_s=round(compile_s, 3), target_s=0.08,
             mean_speed_m_s=round(float(r.mean_velocity(30.0)[0]), 4))
    return walls["prescribed"]


def bench_mujoco(symfish_wall: float) -> None:
    try:
        from symfish.swim.mujoco_check import mujoco_swim
    except ImportError:
        emit(bench="mujoco_rollout_60s", skipped="mujoco not installed")
        return
    fish = build_fish("paper_fish", "lh-quadratic", mode="prescribed")
    p = wave_params(fish.model, SwimWave(f_hz=1.1))
    motion = ramped(chord_joint_motion(fish.model, fish.family), 0.5)
    runs = [mujoco_swim(fish.model, motion, p, 60.0) for _ in range(3)]
    wall = min(r.wall_s for r in runs)
    emit(bench="mujoco_rollout_60s", steps=60000, wall_s=round(wall, 4),
         us_per_step=round(wall / 60000 * 1e6, 3), fluid_model=runs[0].fluid_model,
         mean_speed_m_s=round(float(runs[0].mean_velocity[0]), 5),
         speedup_symfish_vs_mujoco=round(wall / symfish_wall, 2), target_speedup=5.0)


def bench_ore() -> None:
    fish = build_fish("paper_fish", "lh-quadratic", mode="torque")
    del fish
    for n in (25, 50):
        f, lam = np.linspace(0.0, 2.8, n), np.linspace(1.2, 2.2, n)
        t0 = time.perf_counter()
        s = run_sweep(f, lam)
        total = time.perf_counter() - t0
        fp, lp, up = s.peak()
        emit(bench="ore", grid=f"{n}x{n}", swims=n * n, swim_s=10.0, dt_s=0.01,
             sweep_wall_s=round(s.meta["wall_s"], 3), total_with_setup_s=round(total, 3),
             us_per_swim=round(s.meta["wall_s"] / (n * n) * 1e6, 1), executor=s.meta["executor"],
             peak_speed_m_s=round(up, 4), peak_f_hz=round(fp, 3), peak_wavelength_L=round(lp, 3),
             target_s=5.0 if n == 50 else None)


if __name__ == "__main__":
    wall = bench_swims()
    bench_mujoco(wall)
    bench_ore()
