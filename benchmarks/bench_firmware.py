"""Firmware benchmark: avr-size, simulated pulse error, 2x500 upload time, parser fuzz.

Prints one JSON line per measurement. Needs gcc-avr, avr-libc, simavr,
libsimavr-dev (and clang for the fuzz line); run from the repository root:
``.venv/bin/python benchmarks/bench_firmware.py``.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from symfish.export.c_header import table_to_c_header
from symfish.export.table import SetpointTable
from symfish.link.board import Board
from symfish.link.protocol import MsgType, decode_frame
from symfish.link.simulator import SimulatedBoard, run_sim
from symfish.link.upload import upload

ROOT = Path(__file__).resolve().parents[1]
FW = ROOT / "codegen" / "firmware"
BUILD = FW / "build" / "bench"
F = 16_000_000
MCUS = ("atmega328p", "atmega2560")
CAPACITY = {"atmega328p": (32768, 2048), "atmega2560": (262144, 8192)}


def emit(**row: object) -> None:
    print(json.dumps(row), flush=True)


def sine(n: int, amp: float) -> SetpointTable:
    i = np.arange(n)[:, None]
    pulses = np.rint(1500 + amp * np.sin(2 * np.pi * i / n + np.array([[0.0, 1.0]]))).astype(int)
    return SetpointTable(("j1", "j2"), 50.0, pulses, (900, 900), (2100, 2100), (1500, 1500))


def build(table: SetpointTable) -> None:
    BUILD.mkdir(parents=True, exist_ok=True)
    header = BUILD / "bench_table.h"
    header.write_text(table_to_c_header(table))
    subprocess.run(
        ["make", "-s", "-C", str(FW), f"BUILD={BUILD}", f"TABLE={header}", "all"], check=True, capture_output=True
    )


def sizes() -> None:
    for mcu in MCUS:
        out = subprocess.run(
            ["avr-size", "-A", str(BUILD / mcu / "symfish.elf")], capture_output=True, text=True, check=True
        ).stdout
        sec = {m[0]: int(m[1]) for m in re.findall(r"^(\.\w+)\s+(\d+)", out, re.M)}
        flash = sec[".text"] + sec.get(".data", 0)
        ram = sec.get(".data", 0) + sec.get(".bss", 0) + sec.get(".noinit", 0)
        fmax, rmax = CAPACITY[mcu]
        emit(
            bench="avr_size",
            mcu=mcu,
            table="2x50",
            flash_bytes=flash,
            flash_pct=round(100 * flash / fmax, 1),
            ram_bytes=ram,
            ram_pct=round(100 * ram / rmax, 1),
        )


def pulse_error(table: SetpointTable, seconds: float = 10.0) -> None:
    for mcu in MCUS:
        t0 = time.monotonic()
        rec = run_sim(BUILD / "host" / "harness", BUILD / mcu / "symfish.elf", mcu, seconds)
        wall = time.monotonic() - t0
        errs, periods = [], []
        ramp = _ramp_frames(rec, table)
        for j in range(2):
            us = rec.widths_us(j)[ramp:]
            errs.append(np.abs(us - table.pulses_us[np.arange(len(us)) % table.length, j]))
            periods.append(np.diff(rec.pulses[j][:, 0]) / F)
        err, per = np.concatenate(errs), np.concatenate(periods)
        emit(
            bench="pulse_error",
            mcu=mcu,
            sim_s=seconds,
            wall_s=round(wall, 3),
            ramp_frames=ramp,
            pulses=int(err.size),
            max_error_us=float(err.max()),
            mean_error_us=float(err.mean()),
            frame_period_ms_min=1e3 * float(per.min()),
            frame_period_ms_max=1e3 * float(per.max()),
        )


def _ramp_frames(rec, table: SetpointTable) -> int:
    """Frames of the power-on ramp (neutral to sample 0 within the slew limit) before the table."""
    w = [np.rint(rec.widths_us(j)) for j in range(2)]
    n = min(len(x) for x in w)
    for k in range(min(n, 50)):
        idx = np.arange(n - k) % table.length
        if all(np.array_equal(w[j][k:n], table.pulses_us[idx, j]) for j in range(2)):
            return k
    raise SystemExit("the compiled table never played after the power-on ramp")


def upload_time() -> None:
    mcu, big = "atmega2560", sine(500, 400.0)
    with SimulatedBoard(BUILD / "host" / "harness", BUILD / mcu / "symfish.elf", mcu) as sim:
        with Board(sim.port) as board:
            board.hello()
            report = upload(board, big, progress=False)
    rx, tx = _frames(sim.record.rx), _frames(sim.record.tx)
    begin = next(c for f, c, _ in rx if f.type == MsgType.BEGIN)
    done = next(e for f, _, e in tx if f.payload[:1] == bytes([MsgType.COMMIT]))
    # while the CPU is busy, simavr stamps an edge after the instruction in flight
    us = np.concatenate([sim.record.widths_us(j) for j in range(2)])
    emit(
        bench="upload_2x500",
        mcu=mcu,
        sim_s=round((done - begin) / F, 4),
        wall_s=round(report.wall_s, 4),
        line_s=round(report.line_s, 4),
        frames=report.frames,
        bytes=report.bytes_sent,
        retransmissions=report.retransmissions,
        pulse_stamp_jitter_us=float(np.max(np.abs(us - np.rint(us)))),
    )


def _frames(stream: np.ndarray) -> list[tuple[object, int, int]]:
    out, buf, first = [], bytearray(), 0
    for cycle, byte in stream.tolist():
        if byte:
            first = cycle if not buf else first
            buf.append(byte)
        elif buf:
            try:
                out.append((decode_frame(bytes(buf)), first, cycle))
            except Exception:  # noqa: BLE001 - a corrupted frame is just skipped here
                pass
            buf = bytearray()
    return out


def fuzz() -> None:
    proc = subprocess.run(["make", "-s", "-C", str(FW), f"BUILD={BUILD}", "fuzz"], capture_output=True, text=True)
    if proc.returncode != 0:
        emit(bench="fuzz", skipped="clang missing or fuzz build failed")
        return
    t0 = time.monotonic()
    out = subprocess.run([str(BUILD / "host" / "corpus_run"), "1000000"], capture_output=True, text=True).stdout
    emit(bench="fuzz_corpus", wall_s=round(time.monotonic() - t0, 3), **json.loads(out))


def main() -> int:
    table = sine(50, 300.0)
    build(table)
    sizes()
    pulse_error(table)
    upload_time()
    fuzz()
    return 0


if __name__ == "__main__":
    sys.exit(main())
