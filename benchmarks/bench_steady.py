"""Benchmark: the steady rule's floors (issue 21) — 5 s / 40 s swims and the map against them.

For each fish (the user fish ``tests/data/user-fish/taper5.toml`` with the issue's
wave c3 = 0.15, f = 0.8 Hz; ``tests/data/four_joint_fish.toml`` and ``fish_4link``
with the default wave) one JSON line ``bench="swim5"``:

* ``fixed5_*``: a swim of exactly 5 s (what ``swim --duration 5`` reported before);
* ``until_*``: ``swim --duration 5`` now (on until steady, at most 120 s);
* ``long40_*``: a 40 s swim; ``agree_percent`` = 100 (until / long40 − 1), the floor
  being |·| ≤ 2 % (or the swim says not steady).

Then ``bench="map"`` per fish: an N × N map (default 50; ``--map N``) with the
steady rule (``SweepSpec()`` defaults: 10 s swims, on until steady, at most 30 s)
and its peer, the same map with fixed 10 s swims (``max_duration_s = 10``, the
map's cost before the rule), both wall times in the same run; and ``bench="map_vs_swim"``:
up to ``--cells`` steady cells, evenly spread over the steady ones, each against a
swim by the same rule at a 1 ms step bound sampled every 10 ms (until steady, ≤ 60 s),
``max_abs_percent`` the worst disagreement (floor 2 %).
``--no-map`` skips the maps; ``--fish NAME`` runs one fish.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from symfish.model import load_model  # noqa: E402
from symfish.studies.ore import SweepSpec, run_sweep, sweep_params  # noqa: E402
from symfish.studies.ore_result import STEADY  # noqa: E402
from symfish.swim import run_swim  # noqa: E402
from symfish.swim.fish import build_fish  # noqa: E402
from symfish.swim.settle import simulate_until_steady  # noqa: E402
from symfish.waves import wave_for  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
FISH = {
    "taper5": (str(DATA / "user-fish" / "taper5.toml"), {"c3": 0.15, "f": 0.8}),
    "four_joint_fish": (str(DATA / "four_joint_fish.toml"), {}),
    "fish_4link": ("fish_4link", {}),
}


def emit(**kw: object) -> None:
    print(
        json.dumps({"machine": f"{platform.machine()} {os.cpu_count()} cores", "load": os.getloadavg()[0], **kw}),
        flush=True,
    )


def bench_swims(name: str) -> None:
    path, params = FISH[name]
    model = load_model(path)
    wave = wave_for(model.body_length_m, None, params, None)
    out = {}
    for key, kw in (
        ("fixed5", {"duration_s": 5.0}),
        ("until", {"duration_s": 5.0, "max_duration_s": 120.0}),
        ("long40", {"duration_s": 40.0}),
    ):
        t0 = time.perf_counter()
        rep = run_swim(model=model, wave=wave, **kw)
        out[f"{key}_speed_m_s"] = round(rep.metrics.mean_speed_m_s, 5)
        out[f"{key}_steady"] = rep.steady.steady
        out[f"{key}_swum_s"] = round(float(rep.result.t[-1]), 3)
        out[f"{key}_wall_s"] = round(time.perf_counter() - t0, 3)
    ref = out["long40_speed_m_s"]
    emit(
        bench="swim5",
        fish=name,
        wave=params or "default",
        **out,
        agree_percent=round(100 * (out["until_speed_m_s"] / ref - 1), 3),
        fixed5_error_percent=round(100 * (out["fixed5_speed_m_s"] / ref - 1), 3),
        floor_percent=2.0,
    )


def bench_map(name: str, n: int, cells: int) -> None:
    path, params = FISH[name]
    model = load_model(path)
    family_params = tuple((k, v) for k, v in {**dict(SweepSpec().params), **params}.items() if k != "f")
    spec = SweepSpec(model=path, params=family_params)
    f, lam = np.linspace(0.0, 2.8, n), np.linspace(0.8, 2.2, n)
    build_fish(path, spec.family, mode="torque")
    walls = {}
    for key, s in (("fixed10", SweepSpec(**{**spec.__dict__, "max_duration_s": spec.duration_s})), ("steady", spec)):
        t0 = time.perf_counter()
        sweep = run_sweep(f, lam, spec=s)
        walls[key] = (time.perf_counter() - t0, sweep)
    sweep = walls["steady"][1]
    st = sweep.status
    emit(
        bench="map",
        fish=name,
        grid=f"{n}x{n}",
        wall_fixed10_s=round(walls["fixed10"][0], 3),
        wall_steady_s=round(walls["steady"][0], 3),
        slowdown=round(walls["steady"][0] / walls["fixed10"][0], 3),
        steady=int((st == STEADY).sum()),
        not_steady=int((st == 0).sum()),
        no_beats=int((st == -1).sum()),
        failed=int((st == -2).sum()),
        saturated=int(sweep.saturated.sum()),
        fixed10_cells_steady=int((walls["fixed10"][1].status == STEADY).sum()),
    )
    idx = np.argwhere(st == STEADY)
    pick = idx[np.linspace(0, len(idx) - 1, min(cells, len(idx))).astype(int)] if len(idx) else idx
    fish = build_fish(path, spec.family, mode="torque")
    errs = []
    for i, j in pick:
        w = sweep_params(spec, np.array([f[j]]), np.array([lam[i]]))[0]
        _r, v = simulate_until_steady(fish.system, w, float(f[j]), 10.0, 60.0)
        if v.steady:
            errs.append(100 * (sweep.speed[i, j] / v.speed_m_s - 1))
    emit(
        bench="map_vs_swim",
        fish=name,
        grid=f"{n}x{n}",
        cells=len(errs),
        max_abs_percent=round(float(np.max(np.abs(errs))), 3) if errs else None,
        mean_percent=round(float(np.mean(errs)), 3) if errs else None,
        floor_percent=2.0,
        model_sha256=model.sha256,
    )


if __name__ == "__main__":
    names = [sys.argv[sys.argv.index("--fish") + 1]] if "--fish" in sys.argv else list(FISH)
    n = int(sys.argv[sys.argv.index("--map") + 1]) if "--map" in sys.argv else 50
    cells = int(sys.argv[sys.argv.index("--cells") + 1]) if "--cells" in sys.argv else 10
    for name in names:
        bench_swims(name)
    if "--no-map" not in sys.argv:
        for name in names:
            bench_map(name, n, cells)
