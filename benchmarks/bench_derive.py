"""Benchmark: symbolic derivation time, size and memory vs joints, against sympy.mechanics.

Every measurement runs in a fresh Python subprocess, timed after its imports,
so that times are cold (no memo, no warm SymPy caches) and ``ru_maxrss`` is
that measurement's own peak resident memory. Prints one JSON line each:

* ``derive`` — n = 1…6 joints of the paper-fish-like chain of
  :func:`bench_common.chain_model`, every parameter a symbol, in two flavours
  (``chain``):

  - ``planar`` — the same chain and the same symbols in every tool: DH rows
    with θ0 = d = α = 0 and symbolic ``a_i``; per body a symbolic mass, COM
    (3) and inertia (6); no water. symfish runs
    :func:`symfish.derive.dynamics.derive_chain` on those parameters, then
    ``compile_dynamics`` (full D, C, h, c and every named function; C by
    CasADi AD of the translated D, ``inverse_dynamics`` by RNEA);
    ``KanesMethod`` (n = 1…6) and ``LagrangesMethod`` (n = 1…``LAGRANGE_MAX``:
    it is far slower) form the mass matrix and forcing.
  - ``general`` — ``derive_dynamics(symbolic=True)`` as a user calls it: all
    four DH entries and the entrained water symbolic too; ``KanesMethod`` on
    the general DH chain (no water) up to n = ``KANE_GENERAL_MAX``.

  ``ops`` is the expression-tree operation count (``count_ops``, no sharing)
  of D + h + c (symfish; ``ops_by_matrix`` splits it, C too) or of the mass
  matrix + forcing (sympy.mechanics); ``casadi_instructions`` the size of each
  compiled function; ``growth`` the time ratio to n − 1; ``speedup`` the peer's
  time over symfish's on the same chain and n.
* ``paper_fish`` — numeric-parameter derive + compile of the bundled model.
* ``jit_cache`` — ``jit_dynamics`` in a first process (compiles) and a later
  one (loads the cached shared library from disk), with a private cache.
* ``derive_long`` — the ``planar`` chain at n = ``N_LONG`` joints, symfish with symbolic
  parameters and with numeric ones + water (``derive_dynamics(model)``); ``KanesMethod``
  from n = ``KANE_LONG_FROM`` up while a run stays within ``KANE_BUDGET_S``.
* ``target`` — each Target of issues 2 and 22 with its value, limit and ``met``.

Times are the fastest of ``REPEATS`` processes (slow peers: one run).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["main"]

N_MAX = 6
LAGRANGE_MAX = 3
KANE_GENERAL_MAX = 4
REPEATS = 2
TIMEOUT_S = 900
N_LONG = 12  #: the long chain of issue 22 (derive + compile <= 2 s)
KANE_LONG_FROM, KANE_BUDGET_S = 7, 120  #: KanesMethod from n = 7 up to N_LONG while a run takes <= 120 s


def _maxrss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


# --- children: one measurement each ------------------------------------------------------------


def _symfish_parameters(n: int, general: bool):
    """Symbolic parameters of the n-joint chain, the same set the sympy.mechanics chain has.

    ``general``: ``chain_parameters(symbolic=True)`` as it is — every DH entry
    and the entrained water symbolic too. Otherwise the planar chain: θ0 = d =
    α = 0 exactly, ``a_i`` and every inertial parameter symbolic, no water.
    """
    from dataclasses import replace

    import symengine as se
    from bench_common import chain_model

    from symfish.derive import chain_parameters

    params = chain_parameters(chain_model(n), symbolic=True, water=general)
    if general:
        return params
    zero = se.Integer(0)
    dh = tuple((zero, zero, a, zero) for _, _, a, _ in params.dh)
    bodies = tuple(replace(b, added_mass=(zero,) * 3, added_inertia=(zero,) * 3) for b in params.bodies)
    return replace(params, dh=dh, bodies=bodies)


def _child_symfish(n: int, general: bool) -> dict:
    import symengine as se

    from symfish.compile.functions import compile_dynamics
    from symfish.derive.dynamics import derive_chain

    params = _symfish_parameters(n, general)
    start = time.perf_counter()
    sym = derive_chain(f"chain{n}", "planar", params)
    derived = time.perf_counter()
    dyn = compile_dynamics(sym)
    end = time.perf_counter()
    out = {"seconds": end - start, "derive_s": derived - start, "compile_s": end - derived}
    if n <= N_MAX:  # the symbolic h and C of a long chain take minutes to form and count: not measured
        ops = {
            k: int(sum(se.count_ops(e) for e in M)) for k, M in (("D", sym.D), ("C", sym.C), ("h", sym.h), ("c", sym.c))
        }
        out.update(ops=ops["D"] + ops["h"] + ops["c"], ops_by_matrix=ops)
    return {**out, "casadi_instructions": dyn.instructions()}


def _child_symfish_numeric(n: int, _: bool) -> dict:
    """The same chain as a user derives it: numeric parameters, entrained water on."""
    from bench_common import chain_model

    from symfish.compile.functions import compile_dynamics
    from symfish.derive import derive_dynamics

    model = chain_model(n)
    start = time.perf_counter()
    sym = derive_dynamics(model)
    derived = time.perf_counter()
    dyn = compile_dynamics(sym)
    end = time.perf_counter()
    times = {"seconds": end - start, "derive_s": derived - start, "compile_s": end - derived}
    return {**times, "casadi_instructions": dyn.instructions()}


def _mechanics_chain(n: int, general: bool):
    """The chain in sympy.physics.mechanics: (N, q, u, bodies, loads), all symbolic.

    Frame 0 at ``(x, y)`` with yaw ψ; frame i follows the standard DH row
    ``Rz(θ0_i + q_i) Tz(d_i) Tx(a_i) Rx(α_i)`` with all four symbolic
    (``general``) or only ``a_i`` (planar: θ0 = d = α = 0); each body has a
    symbolic mass, COM (3) and inertia (6) in its frame, and its weight
    ``m g`` along −z.
    """
    import sympy as sp
    import sympy.physics.mechanics as me

    q = me.dynamicsymbols(f"x y psi q1:{n + 1}")
    u = me.dynamicsymbols(f"ux uy upsi u1:{n + 1}")
    g = sp.Symbol("g")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frame = N.orientnew("A0", "Axis", [q[2], N.z])
    origin = O.locatenew("O0", q[0] * N.x + q[1] * N.y)
    frames, origins = [frame], [origin]
    for i in range(n):
        theta0, d, a, alpha = sp.symbols(f"theta0_{i + 1} d_{i + 1} a_{i + 1} alpha_{i + 1}")
        if not general:
            theta0 = d = alpha = sp.Integer(0)
        turned = frame.orientnew(f"B{i + 1}", "Axis", [theta0 + q[3 + i], frame.z])
        origin = origin.locatenew(f"O{i + 1}", d * frame.z + a * turned.x)
        frame = turned.orientnew(f"A{i + 1}", "Axis", [alpha, turned.x]) if general else turned
        frames.append(frame)
        origins.append(origin)
    origins[0].set_vel(N, q[0].diff() * N.x + q[1].diff() * N.y)
    for P, prev, A in zip(origins[1:], origins[:-1], frames[1:], strict=True):
        P.v2pt_theory(prev, N, A)
    bodies, loads = [], []
    for i, (A, P) in enumerate(zip(frames, origins, strict=True)):
        names = "m cx cy cz Ixx Iyy Izz Ixy Iyz Ixz".split()
        m, cx, cy, cz, *moments = sp.symbols([f"{k}_{i}" for k in names])
        com = P.locatenew(f"G{i}", cx * A.x + cy * A.y + cz * A.z)
        com.v2pt_theory(P, N, A)
        bodies.append(me.RigidBody(f"B{i}", com, A, m, (me.inertia(A, *moments), com)))
        loads.append((com, -m * g * N.z))
    return N, q, u, bodies, loads


def _child_kane(n: int, general: bool) -> dict:
    import sympy as sp
    import sympy.physics.mechanics as me

    start = time.perf_counter()
    N, q, u, bodies, loads = _mechanics_chain(n, general)
    kde = [qi.diff() - ui for qi, ui in zip(q, u, strict=True)]
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kde)
    kane.kanes_equations(bodies, loads)
    M, F = kane.mass_matrix, kane.forcing
    end = time.perf_counter()
    return {"seconds": end - start, "ops": int(sp.count_ops(M) + sp.count_ops(F))}


def _child_lagrange(n: int, general: bool) -> dict:
    import sympy as sp
    import sympy.physics.mechanics as me

    start = time.perf_counter()
    N, q, _, bodies, loads = _mechanics_chain(n, general)
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), q, forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    M, F = lm.mass_matrix, lm.forcing
    end = time.perf_counter()
    return {"seconds": end - start, "ops": int(sp.count_ops(M) + sp.count_ops(F))}


def _child_paper_fish(_: int, __: bool) -> dict:
    from symfish.compile.functions import compile_dynamics
    from symfish.derive import derive_dynamics
    from symfish.model import load_model

    start = time.perf_counter()
    model = load_model("paper_fish")
    sym = derive_dynamics(model)
    derived = time.perf_counter()
    compile_dynamics(sym)
    end = time.perf_counter()
    return {"seconds": end - start, "derive_s": derived - start, "compile_s": end - derived}


def _child_jit(_: int, __: bool) -> dict:
    import numpy as np

    from symfish.compile.build import jit_dynamics
    from symfish.model import load_model

    start = time.perf_counter()
    dyn, cached = jit_dynamics(load_model("paper_fish"))
    end = time.perf_counter()
    tau = np.array(dyn.inverse_dynamics(np.zeros(dyn.n_q), np.zeros(dyn.n_q), np.ones(dyn.n_q)))
    return {"seconds": end - start, "cached": cached, "works": bool(np.all(np.isfinite(tau)))}


CHILDREN = {
    "symfish": _child_symfish,
    "symfish_numeric": _child_symfish_numeric,
    "kane": _child_kane,
    "lagrange": _child_lagrange,
    "paper_fish": _child_paper_fish,
    "jit": _child_jit,
}

#: (tool, chain) → largest n measured; the general-DH sympy.mechanics runs are slow
PLAN = {
    ("symfish", "planar"): N_MAX,
    ("kane", "planar"): N_MAX,
    ("lagrange", "planar"): LAGRANGE_MAX,
    ("symfish", "general"): N_MAX,
    ("kane", "general"): KANE_GENERAL_MAX,
}


def _child(kind: str, n: int, chain: str) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import casadi  # noqa: F401  - imports are not timed
    import symengine  # noqa: F401
    import sympy.physics.mechanics  # noqa: F401

    import symfish.compile.functions  # noqa: F401

    before = _maxrss_mib()
    result = CHILDREN[kind](n, chain == "general")
    result.update(rss_after_imports_mib=round(before, 1), peak_rss_mib=round(_maxrss_mib(), 1))
    print(json.dumps(result))


# --- parent ------------------------------------------------------------------------------------


def _run_once(kind: str, n: int, chain: str, env: dict | None, timeout: float = TIMEOUT_S) -> dict:
    cmd = [sys.executable, __file__, "--child", kind, str(n), chain]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})})
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout} s"}
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines()
        return {"error": lines[-1] if lines else f"exit status {proc.returncode}"}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _run(
    kind: str, n: int = 0, chain: str = "planar", env: dict | None = None, repeats: int = 1, timeout: float = TIMEOUT_S
) -> dict:
    """The fastest of ``repeats`` fresh-process runs (peak memory: the largest)."""
    runs = [_run_once(kind, n, chain, env, timeout) for _ in range(repeats)]
    good = [r for r in runs if "seconds" in r]
    if not good:
        return runs[-1]
    best = dict(min(good, key=lambda r: r["seconds"]))
    best["peak_rss_mib"] = max(r["peak_rss_mib"] for r in good)
    best["runs"] = len(good)
    return best


def _emit(bench: str, **fields: object) -> None:
    print(json.dumps({"bench": bench, **fields}, sort_keys=True), flush=True)


def _round(row: dict) -> dict:
    return {k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()}


def _scaling() -> dict[tuple[str, str], dict[int, dict]]:
    results: dict[tuple[str, str], dict[int, dict]] = {key: {} for key in PLAN}
    for n in range(1, N_MAX + 1):
        for (tool, chain), n_max in PLAN.items():
            if n > n_max:
                continue
            slow = tool == "lagrange" or (tool == "kane" and chain == "general")
            row = _run(tool, n, chain, repeats=1 if slow else REPEATS)
            results[tool, chain][n] = row
            previous = results[tool, chain].get(n - 1, {}).get("seconds")
            if previous and "seconds" in row:
                row["growth"] = row["seconds"] / previous
            out = {"tool": tool, "chain": chain, "joints": n, "parameters": "symbolic", **row}
            ours = results["symfish", chain].get(n, {}).get("seconds")
            if tool != "symfish" and ours and "seconds" in row:
                out.update(symfish_s=ours, ratio_symfish_vs_peer=ours / row["seconds"], speedup=row["seconds"] / ours)
            _emit("derive", **_round(out))
    return results


def _long_chain() -> dict:
    """The N_LONG-joint planar chain: symfish (symbolic and numeric parameters) and KanesMethod's climb."""
    rows = {}
    for kind, parameters in (("symfish", "symbolic"), ("symfish_numeric", "numeric")):
        rows[parameters] = row = _run(kind, N_LONG, "planar", repeats=REPEATS)
        _emit("derive_long", tool="symfish", chain="planar", joints=N_LONG, parameters=parameters, **_round(row))
    for n in range(KANE_LONG_FROM, N_LONG + 1):  # symfish at the same n in the same run, for the ratio
        ours = rows["symbolic"] if n == N_LONG else _run("symfish", n, "planar", repeats=REPEATS)
        row = _run("kane", n, "planar", timeout=KANE_BUDGET_S)
        out = {"tool": "kane", "chain": "planar", "joints": n, "parameters": "symbolic", "budget_s": KANE_BUDGET_S}
        if "seconds" in row and "seconds" in ours:
            out.update(symfish_s=ours["seconds"], speedup=row["seconds"] / ours["seconds"])
        _emit("derive_long", **_round({**out, **row}))
        if "seconds" not in row:
            break
    return rows


def _targets(results: dict[tuple[str, str], dict[int, dict]], paper: dict, jit: dict, long: dict) -> None:
    planar, general = results["symfish", "planar"], results["symfish", "general"]
    times = {n: r["seconds"] for n, r in planar.items() if "seconds" in r}
    growth = None  # geometric mean over n = 3 … N_MAX: single steps are too noisy on shared cores
    if 3 in times and N_MAX in times:
        growth = (times[N_MAX] / times[3]) ** (1.0 / (N_MAX - 3))
    peak = max((r.get("peak_rss_mib", 0.0) for rows in results.values() for r in rows.values()), default=0.0)
    six = planar.get(N_MAX, {}).get("seconds")
    checks = [
        ("paper fish derive + compile <= 0.5 s", paper.get("seconds"), 0.5),
        (f"{N_MAX}-joint planar chain, symbolic, derive + compile <= 2 s", six, 2.0),
        (
            f"{N_MAX}-joint general-DH chain + water, symbolic, derive + compile <= 2 s",
            general.get(N_MAX, {}).get("seconds"),
            2.0,
        ),
        (f"per-joint time growth <= 1.8x (planar; geometric mean n = 3 -> {N_MAX})", growth, 1.8),
        ("peak memory <= 1 GiB (MiB, worst child)", peak, 1024.0),
        ("second jit_dynamics (cached .so from disk) <= 10 ms (s)", jit.get("seconds"), 0.010),
    ]
    checks += [
        (f"{N_LONG}-joint planar chain, {p}, derive + compile <= 2 s (issue 22)", long[p].get("seconds"), 2.0)
        for p in ("symbolic", "numeric")
    ]
    for name, value, limit in checks:
        _emit(
            "target",
            name=name,
            value=None if value is None else round(value, 4),
            limit=limit,
            met=value is not None and value <= limit,
        )
    kane = results["kane", "planar"].get(N_MAX, {}).get("seconds")
    if six and kane:
        _emit(
            "target",
            name=f"{N_MAX}-joint planar chain >= 5x faster than KanesMethod",
            value=round(kane / six, 2),
            limit=5.0,
            met=kane / six >= 5.0,
        )


def main() -> None:
    """Run every measurement (each in a subprocess) and print JSON lines."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_common import machine_info

    _emit("machine", **machine_info())
    results = _scaling()
    paper = _run("paper_fish", repeats=REPEATS)
    _emit("paper_fish", parameters="numeric", water=True, **_round(paper))
    with tempfile.TemporaryDirectory() as cache:
        first = _run("jit", env={"SYMFISH_CACHE": cache})
        second = _run("jit", env={"SYMFISH_CACHE": cache}, repeats=REPEATS)
    _emit("jit_cache", run="first (compiles)", **_round(first))
    _emit("jit_cache", run="later (loads from disk)", **_round(second))
    long = _long_chain()
    _targets(results, paper, second, long)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--child":
        _child(sys.argv[2], int(sys.argv[3]), sys.argv[4])
    else:
        main()
