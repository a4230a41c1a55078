"""Body-wave evaluation cost per (x, t) sample: symfish (compiled CasADi) vs peers.

Prints one JSON object per line. Peers in the same run: a plain NumPy formula
of the same wave (values, and hand-written analytic derivatives) and a naive
CasADi call of the scalar Function on 1×N rows.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from symfish.waves import get_family, lighthill, make_wave

L, K, F = 0.45, 2 * math.pi / 0.43, 1.1
N = 10_000


def per_sample_ns(fn: Callable[[], Any], n: int = N, repeat: int = 20) -> float:
    fn()
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best / n * 1e9


def emit(**row: Any) -> None:
    print(json.dumps(row, sort_keys=True))


def numpy_lh_cubic(x: np.ndarray, t: np.ndarray, p: dict[str, float]) -> np.ndarray:
    env = p["c1"] * x + p["c2"] * x**2 + p["c3"] * x**3
    return env * np.sin(p["k"] * x - 2 * math.pi * p["f"] * t)


def numpy_lh_cubic_derivatives(x: np.ndarray, t: np.ndarray, p: dict[str, float]) -> tuple:
    w, k = 2 * math.pi * p["f"], p["k"]
    env = p["c1"] * x + p["c2"] * x**2 + p["c3"] * x**3
    denv = p["c1"] + 2 * p["c2"] * x + 3 * p["c3"] * x**2
    ddenv = 2 * p["c2"] + 6 * p["c3"] * x
    ph = k * x - w * t
    s, c = np.sin(ph), np.cos(ph)
    h_x = denv * s + env * k * c
    return (
        env * s,
        -w * env * c,
        h_x,
        -w * w * env * s,
        -w * (denv * c - env * k * s),
        ddenv * s + 2 * denv * k * c - env * k * k * s,
    )


def main() -> None:
    rng = np.random.default_rng(0)
    x, t = rng.uniform(0, L, N), rng.uniform(0, 2, N)
    xr, tr = x[None, :], t[None, :]
    for name in ("lh-cubic", "dirichlet", "nurbs-cubic", "dirichlet-damped"):
        w = make_wave(name, L=L, k=K, f=F)
        fam = get_family(name)
        t0 = time.perf_counter()
        w.derivatives(x[:10], t[:10])
        w.h(x[:10], t[:10])
        emit(bench="wave_build_s", family=name, impl="symfish", value=time.perf_counter() - t0)
        emit(bench="wave_h_ns_per_sample", family=name, impl="symfish", n=N, value=per_sample_ns(lambda w=w: w.h(x, t)))
        emit(
            bench="wave_derivs_ns_per_sample",
            family=name,
            impl="symfish",
            n=N,
            outputs=6,
            value=per_sample_ns(lambda w=w: w.derivatives(x, t)),
        )
        f = fam.function()
        emit(
            bench="wave_derivs_ns_per_sample",
            family=name,
            impl="casadi-naive-row-call",
            n=N,
            outputs=6,
            value=per_sample_ns(lambda f=f, w=w: f(xr, tr, w.p, L)),
        )
    w = make_wave("lh-cubic", L=L, k=K, f=F)
    emit(
        bench="wave_h_ns_per_sample",
        family="lh-cubic",
        impl="numpy-formula",
        n=N,
        value=per_sample_ns(lambda: numpy_lh_cubic(x, t, w.params)),
    )
    emit(
        bench="wave_derivs_ns_per_sample",
        family="lh-cubic",
        impl="numpy-analytic",
        n=N,
        outputs=6,
        value=per_sample_ns(lambda: numpy_lh_cubic_derivatives(x, t, w.params)),
    )
    ref = numpy_lh_cubic_derivatives(x, t, w.params)
    got = w.derivatives(x, t)
    err = max(
        float(np.max(np.abs(a - getattr(got, n))))
        for a, n in zip(ref, ("h", "h_t", "h_x", "h_tt", "h_xt", "h_xx"), strict=True)
    )
    emit(bench="wave_derivs_max_abs_diff_vs_numpy", family="lh-cubic", value=err)
    emit(
        bench="lighthill_us_per_call",
        family="lh-cubic",
        impl="symfish",
        n_per_period=256,
        value=per_sample_ns(lambda: lighthill(w, U=0.15, span=0.08), n=1, repeat=50) / 1e3,
    )


if __name__ == "__main__":
    main()
