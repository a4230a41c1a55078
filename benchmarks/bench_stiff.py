"""Benchmark: stiff fish at full speed (issue 22 item 3) — the ORE map with RK4 and with the step
chosen from the model (ROS34PW2 where RK4's step is set by the stiffness), in the same run.

Per fish (``paper_fish``, ``fish_4link``, the 4-joint test fish ``tests/data/four_joint_fish.toml``)
one JSON line ``bench="ore_map"`` per method: an N × N map (default 50; ``--map N``,
0–2.8 Hz × 0.8–2.2 L, ``SweepSpec()`` defaults: the steady rule, 10 ms step bound, 0.1 s
samples) with ``SweepSpec(method="rk4")`` (RK4 at its stable step, the peer) and the
default ``"auto"``; ``wall_s`` (compile excluded: each integrator is built before the clock
starts; ``step_choice_s``, the pilots of :func:`~symfish.studies.ore.sweep_steps`, is timed
apart before it), ``method``, ``dt_s`` (the smallest), ``dt_s_bands`` (the bands' steps),
and for ``auto`` the agreement with the RK4 map over the cells steady in both
(``speed_max_abs_percent``, ``speed_median_abs_percent``, the same for the mean positive
servo power) and ``speedup_vs_rk4``; then ``bench="ratio"`` per fish: its map's wall ÷ the
paper fish's, for each method (floor ≤ 2 with the default), in wall and in CPU time (``cpu_s``:
this process and the sweep's pool workers; less inflated by other load). A ``machine`` line first.
``--fish NAME`` runs one fish (ratios then need the paper fish in the same run).
"""

from __future__ import annotations

import json
import os
import platform
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_common import vector_isa  # noqa: E402

from symfish.infra.executor import LocalExecutor  # noqa: E402
from symfish.studies.ore import SweepSpec, run_sweep, sweep_params, sweep_steps  # noqa: E402
from symfish.studies.ore_cells import chunk_swim  # noqa: E402
from symfish.studies.ore_result import STEADY  # noqa: E402
from symfish.swim.fish import build_fish  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
FISH = {"paper_fish": "paper_fish", "fish_4link": "fish_4link", "four_joint_fish": str(DATA / "four_joint_fish.toml")}


def _cpu_s() -> float:
    """CPU seconds of this process and its finished children (the sweep's pool workers): a
    measure of the work that a loaded machine's other processes do not inflate as they do wall time."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def emit(**kw: object) -> None:
    print(json.dumps(kw), flush=True)


def _agreement(a: np.ndarray, b: np.ndarray, ok: np.ndarray) -> tuple[float | None, float | None]:
    if not ok.any():
        return None, None
    rel = 100 * np.abs(a[ok] / b[ok] - 1)
    return round(float(rel.max()), 3), round(float(np.median(rel)), 3)


def bench_fish(name: str, n: int) -> dict:
    path = FISH[name]
    f, lam = np.linspace(0.0, 2.8, n), np.linspace(0.8, 2.2, n)
    out = {}
    for method in ("rk4", "auto"):
        spec = SweepSpec(model=path, method=method)
        system = build_fish(path, spec.family, mode="torque").system
        order = np.arange(n * n).reshape(n, n).T.ravel()
        t0 = time.perf_counter()
        choices = sweep_steps(spec, sweep_params(spec, f, lam)[order], LocalExecutor())  # as run_sweep: kept
        choose_s = time.perf_counter() - t0
        for choice in {c for c in choices if c.method != "cvodes"}:  # compiled before the clock starts
            chunk_swim(system, spec, choice)
        t0, c0 = time.perf_counter(), _cpu_s()
        sweep = run_sweep(f, lam, spec=spec)
        out[method] = (time.perf_counter() - t0, sweep, choose_s, _cpu_s() - c0)
    (w_rk, s_rk, _, c_rk), (w_au, s_au, _, c_au) = out["rk4"], out["auto"]
    both = (s_rk.status == STEADY) & (s_au.status == STEADY) & (s_rk.speed > 1e-3)
    sp = _agreement(s_au.speed, s_rk.speed, both)
    pw = _agreement(s_au.power, s_rk.power, both & (s_rk.power > 0))
    for method, (wall, s, choose_s, cpu) in out.items():
        row = {
            "bench": "ore_map",
            "fish": name,
            "grid": f"{n}x{n}",
            "method_option": method,
            "method": s.meta["method"],
            "dt_s": round(s.meta["dt_s"], 6),
            "dt_s_bands": sorted({round(float(d), 6) for d in s.meta["dt_s_grid"].ravel()}),
            "wall_s": round(wall, 3),
            "cpu_s": round(cpu, 3),
            "step_choice_s": round(choose_s, 3),
            "steady": int((s.status == STEADY).sum()),
            "saturated": int(s.saturated.sum()),
            "load_average_1min": os.getloadavg()[0],
        }
        if method == "auto":
            row.update(
                speedup_vs_rk4=round(w_rk / w_au, 3),
                cells_compared=int(both.sum()),
                speed_max_abs_percent=sp[0],
                speed_median_abs_percent=sp[1],
                power_max_abs_percent=pw[0],
                power_median_abs_percent=pw[1],
            )
        emit(**row)
    return {"auto": w_au, "rk4": w_rk, "auto_cpu": c_au, "rk4_cpu": c_rk}


if __name__ == "__main__":
    n = int(sys.argv[sys.argv.index("--map") + 1]) if "--map" in sys.argv else 50
    names = [sys.argv[sys.argv.index("--fish") + 1]] if "--fish" in sys.argv else list(FISH)
    emit(
        bench="machine",
        machine=f"{platform.machine()} {os.cpu_count()} cores",
        cpu=platform.processor() or platform.machine(),
        vector_isa=vector_isa(),
        load_average_1min=os.getloadavg()[0],
    )
    walls = {name: bench_fish(name, n) for name in names}
    if "paper_fish" in walls:
        ref = walls["paper_fish"]
        for name, w in walls.items():
            emit(
                bench="ratio",
                fish=name,
                grid=f"{n}x{n}",
                auto_vs_paper_fish_auto=round(w["auto"] / ref["auto"], 3),
                rk4_vs_paper_fish_rk4=round(w["rk4"] / ref["rk4"], 3),
                auto_cpu_vs_paper_fish_auto=round(w["auto_cpu"] / ref["auto_cpu"], 3),
                rk4_cpu_vs_paper_fish_rk4=round(w["rk4_cpu"] / ref["rk4_cpu"], 3),
                floor=2.0,
                met=bool(w["auto"] / ref["auto"] <= 2.0),
                load_average_1min=os.getloadavg()[0],
            )
