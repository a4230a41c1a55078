"""Benchmark: how long the command line takes to answer ``--help``, with its peers in the same run.

Prints JSON lines (``bench`` names each):

* ``machine`` — cores and the 1-minute load average (the 2 cores are shared);
* ``startup`` — one line per command: ``symfish --help`` and ``symfish VERB --help`` for every verb,
  and the peers: a bare interpreter (``python -c pass``) and ``python -c "import numpy"`` /
  ``"import casadi"`` (what the command line must not load to answer); the median and the
  best of ``--repeat`` runs (s) and the modules the command left loaded (target ≤ 0.3 s for
  the ``symfish`` lines on a quiet machine);
* ``identify`` — issue 22's warm ``symfish identify`` of ``srl_tendon_fish`` on the bundled pair
  (``markers_f1_00`` + ``markers_f1_75``, plot and files included) after one run that fills the
  replay cache: wall median and best of ``--identify-repeat`` runs (s), their CPU median (s, every
  thread, the page's child process included), the fit's own seconds (``identify.json``), how many
  runs started with a core idle (``page_beside_runs``: those draw identify.png in a child process
  beside the fit and replay the two recordings side by side, the others both in turn,
  :mod:`symfish.identify.page`, :func:`symfish.identify.run.run_identify`), whether every run wrote the
  same fit (values, errors, covariance), and beside it in the same run the peer ``imports_s``: a bare
  interpreter importing what the verb needs (NumPy, SciPy's optimiser, CasADi, Matplotlib's
  pyplot), the floor no change to symfish can go below; the floor 3 s (median, quiet machine).
  Python keeps its bytecode cache for these runs as it does by default (``bytecode_cache``: the
  compiled modules under the run's temporary folder, ``PYTHONPYCACHEPREFIX``, filled by the first
  run, whatever ``PYTHONDONTWRITEBYTECODE`` the caller has: a warm command reads its modules'
  bytecode, it does not compile the ~70 symfish sources it imports again, ~0.1 s); alternated with
  them in the same loop, the same runs without it (``no_bytecode_cache``: every module without a
  cached ``.pyc`` compiled from source each run, as under ``PYTHONDONTWRITEBYTECODE=1`` with an
  editable install, the condition of this benchmark's figures before 2026-12-24 20:22 UTC).

Run: ``.venv/bin/python benchmarks/bench_cli.py [--repeat 7] [--identify-repeat 7]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from symfish.cli import VERBS
from symfish.data import data_path
from symfish.infra.background import a_core_is_free

COUNT = "import sys, atexit; atexit.register(lambda: print(len(sys.modules), file=sys.stderr)); "


def _run(code: str, repeat: int) -> dict:
    times, modules = [], 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", COUNT + code], capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        modules = int(done.stderr.strip().splitlines()[-1])
    return {"median_s": round(statistics.median(times), 4), "best_s": round(min(times), 4), "modules": modules}


IDENTIFY_FLOOR_S = 3.0  #: issue 22: warm symfish identify on the bundled pair, plot and files included
IMPORTS = "import numpy, scipy.optimize, casadi, matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot"


def _identify_argv(out: Path) -> list[str]:
    markers = [str(data_path(f"fishsim/markers_f1_{n}.csv")) for n in ("00", "75")]
    return [
        sys.executable,
        "-m",
        "symfish.cli",
        "identify",
        "srl_tendon_fish",
        "--markers",
        markers[0],
        "--markers",
        markers[1],
        "--fps",
        "60",
        "--scale",
        "0,1=0.142",
        "--head",
        "0,1",
        "--out",
        str(out),
    ]


def _fit_of(out: Path) -> tuple:
    doc = json.loads((out / "identify.json").read_text())
    return doc["values"], doc["std_errors"], doc["covariance"], doc["fit_seconds"]


def _environments(tmp: str) -> dict[str, dict[str, str]]:
    """The runs' environments: Python's bytecode cache kept (in ``tmp``), and none (module docstring)."""
    cached = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    cached["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
    bare = {k: v for k, v in os.environ.items() if k != "PYTHONPYCACHEPREFIX"}
    bare["PYTHONDONTWRITEBYTECODE"] = "1"
    return {"bytecode_cache": cached, "no_bytecode_cache": bare}


def _identify(repeat: int) -> dict:
    """The warm identify runs (one first to fill the caches) and the imports peer, interleaved, with
    Python's bytecode cache and without it, alternated."""
    walls, cpus, peers, fits, idle = ({"bytecode_cache": [], "no_bytecode_cache": []} for _ in range(5))
    with tempfile.TemporaryDirectory() as tmp:
        out, envs = Path(tmp) / "out", _environments(tmp)
        # fills the replay cache and the bytecode cache
        subprocess.run(_identify_argv(out), capture_output=True, check=True, env=envs["bytecode_cache"])
        subprocess.run([sys.executable, "-c", IMPORTS], capture_output=True, check=True, env=envs["bytecode_cache"])
        for k in range(repeat):
            for mode, env in sorted(envs.items(), reverse=k % 2 == 1):  # each mode first in every other round
                idle[mode].append(a_core_is_free())  # the rule run_identify applies as it starts
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run(_identify_argv(out), capture_output=True, check=True, env=env)
                walls[mode].append(time.perf_counter() - t0)
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpus[mode].append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
                fits[mode].append(_fit_of(out))
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-c", IMPORTS], capture_output=True, check=True, env=env)
                peers[mode].append(time.perf_counter() - t0)
    every = fits["bytecode_cache"] + fits["no_bytecode_cache"]
    median = statistics.median(walls["bytecode_cache"])
    return {
        **_figures(walls["bytecode_cache"], cpus["bytecode_cache"], fits["bytecode_cache"], peers["bytecode_cache"]),
        "page_beside_runs": sum(idle["bytecode_cache"]),
        "no_bytecode_cache": {
            **_figures(
                walls["no_bytecode_cache"],
                cpus["no_bytecode_cache"],
                fits["no_bytecode_cache"],
                peers["no_bytecode_cache"],
            ),
            "page_beside_runs": sum(idle["no_bytecode_cache"]),
        },
        "same_fit": all(f[:3] == every[0][:3] for f in every),
        "floor_s": IDENTIFY_FLOOR_S,
        "met": median <= IDENTIFY_FLOOR_S,
        "load_1min_after": os.getloadavg()[0],
    }


def _figures(walls: list[float], cpus: list[float], fits: list[tuple], peers: list[float]) -> dict:
    """Median and best wall, median CPU and fit seconds, and the imports peer's median (s)."""
    return {
        "median_s": round(statistics.median(walls), 3),
        "best_s": round(min(walls), 3),
        "cpu_median_s": round(statistics.median(cpus), 3),
        "fit_median_s": round(statistics.median(f[3] for f in fits), 3),
        "imports_s": round(statistics.median(peers), 3),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--identify-repeat", type=int, default=7, help="warm symfish identify runs (0: none)")
    args = ap.parse_args()
    print(json.dumps({"bench": "machine", "cores": os.cpu_count(), "load_1min": os.getloadavg()[0]}))
    peers = {
        "python -c pass": "pass",
        "python -c 'import numpy'": "import numpy",
        "python -c 'import casadi'": "import casadi",
    }
    for name, code in peers.items():
        print(json.dumps({"bench": "startup", "command": name, "peer": True, **_run(code, args.repeat)}))
    for argv in (["--help"], *([verb, "--help"] for verb in VERBS)):
        code = f"from symfish.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass"
        print(
            json.dumps(
                {"bench": "startup", "command": "symfish " + " ".join(argv), "peer": False, **_run(code, args.repeat)}
            )
        )
    if args.identify_repeat > 0:
        print(json.dumps({"bench": "identify", "runs": args.identify_repeat, **_identify(args.identify_repeat)}))


if __name__ == "__main__":
    main()
