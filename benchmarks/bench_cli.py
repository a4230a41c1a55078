"""Benchmark: how long the command line takes to answer ``--help``, with its peers in the same run.

Prints JSON lines (``bench`` names each):

* ``machine`` — cores and the 1-minute load average (the 2 cores are shared);
* ``startup`` — one line per command: ``symfish --help`` and ``symfish VERB --help`` for every verb,
  and the peers: a bare interpreter (``python -c pass``) and ``python -c "import numpy"`` /
  ``"import casadi"`` (what the command line must not load to answer); the median and the
  best of ``--repeat`` runs (s) and the modules the command left loaded (target ≤ 0.3 s for
  the ``symfish`` lines on a quiet machine).

Run: ``.venv/bin/python benchmarks/bench_cli.py [--repeat 7]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

from symfish.cli import VERBS

COUNT = "import sys, atexit; atexit.register(lambda: print(len(sys.modules), file=sys.stderr)); "


def _run(code: str, repeat: int) -> dict:
    times, modules = [], 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", COUNT + code], capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        modules = int(done.stderr.strip().splitlines()[-1])
    return {"median_s": round(statistics.median(times), 4), "best_s": round(min(times), 4), "modules": modules}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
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


if __name__ == "__main__":
    main()
