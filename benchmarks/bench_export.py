"""Benchmark: setpoint-table export, against plain NumPy / json peers in the same run.

A 3-joint × 10^4-sample table (fish_4link, 50 Hz sine gait). Prints one JSON
line per measurement: name, median seconds over ``REPEATS`` runs, output bytes
and the peer's median seconds on the same data. symfish writers include every
check (limits, metadata), the CRC/sha256 and an atomic write with fsync; the
peers do none of that, so the ratio is the price of those guarantees.
"""

from __future__ import annotations

import io
import json
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from symfish.export import (
    build_table,
    read_csv,
    read_json,
    render_table,
    write_c_header,
    write_csv,
    write_json,
)
from symfish.model import load_model

__all__ = ["main"]

REPEATS = 7
SAMPLES = 10_000


def _median_s(fn: Callable[[], object]) -> float:
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _emit(
    name: str, seconds: float, peer: str | None = None, peer_s: float | None = None, size: int | None = None
) -> None:
    row: dict[str, object] = {
        "bench": name,
        "median_s": round(seconds, 6),
        "samples": SAMPLES,
        "joints": 3,
        "repeats": REPEATS,
    }
    if size is not None:
        row["bytes"] = size
    if peer is not None and peer_s is not None:
        row.update(peer=peer, peer_median_s=round(peer_s, 6), ratio=round(seconds / peer_s, 2))
    print(json.dumps(row, sort_keys=True))


def main() -> None:
    """Run every measurement and print JSON lines."""
    model = load_model("fish_4link")
    t = np.arange(SAMPLES) / 50.0
    angles = np.stack([0.3 * np.sin(2 * np.pi * 1.1 * t - 0.7 * j) for j in range(3)], axis=1)
    _emit("build_table", _median_s(lambda: build_table(model, angles, 50.0)))
    table = build_table(model, angles, 50.0, metadata={"wave": {"family": "lh-cubic"}})
    pulses = np.asarray(table.pulses_us)
    columns = np.column_stack([t, pulses, angles])
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        csv = write_csv(table, d / "t.csv")
        peer_fmt = "%.6f" + ",%d" * 3 + ",%.9f" * 3
        _emit(
            "write_csv",
            _median_s(lambda: write_csv(table, d / "t.csv")),
            "numpy.savetxt",
            _median_s(lambda: np.savetxt(d / "p.csv", columns, fmt=peer_fmt, delimiter=",")),
            csv.stat().st_size,
        )
        _emit(
            "render_csv (no I/O)",
            _median_s(lambda: render_table(table, "csv")),
            "numpy.savetxt to StringIO",
            _median_s(lambda: np.savetxt(io.StringIO(), columns, fmt=peer_fmt)),
        )
        js = write_json(table, d / "t.json")

        def peer_json() -> str:
            doc = {"samples": pulses.tolist(), "angles_rad": angles.tolist()}
            return json.dumps(doc, sort_keys=True)

        _emit(
            "write_json",
            _median_s(lambda: write_json(table, d / "t.json")),
            "json.dumps + write_text",
            _median_s(lambda: (d / "p.json").write_text(peer_json())),
            js.stat().st_size,
        )
        _emit(
            "render_json (no I/O)",
            _median_s(lambda: render_table(table, "json")),
            "json.dumps of tolist()",
            _median_s(peer_json),
        )
        h = write_c_header(table, d / "t.h", host_only=True)
        _emit(
            "write_c_header",
            _median_s(lambda: write_c_header(table, d / "t.h", host_only=True)),
            "numpy.savetxt rows '  {%d, %d, %d},'",
            _median_s(lambda: np.savetxt(d / "p.h", pulses, fmt="  {%d, %d, %d},")),
            h.stat().st_size,
        )
        _emit(
            "read_csv",
            _median_s(lambda: read_csv(csv)),
            "numpy.loadtxt",
            _median_s(lambda: np.loadtxt(csv, delimiter=",", comments="#", skiprows=15)),
        )
        _emit(
            "read_json",
            _median_s(lambda: read_json(js)),
            "json.loads(read_text)",
            _median_s(lambda: json.loads(js.read_text())),
        )


if __name__ == "__main__":
    main()
