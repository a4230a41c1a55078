"""Helpers of the firmware tests: tables, headers, builds, pulse checks."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from symfish.export.c_header import table_to_c_header
from symfish.export.table import SetpointTable
from symfish.link.simulator import SimRecord

FIRMWARE = Path(__file__).resolve().parents[2] / "codegen" / "firmware"
CYCLES_PER_US = 16


def require(tools: list[str], headers: list[str] = ()) -> None:
    """Skip (locally) or fail (CI=true) when a tool or header is missing."""
    missing = [t for t in tools if shutil.which(t) is None]
    missing += [h for h in headers if not Path(h).is_file()]
    if missing:
        msg = f"firmware toolchain missing: {', '.join(missing)} (run `make apt`)"
        if os.environ.get("CI") == "true":
            pytest.fail(msg)
        pytest.skip(msg)


def sine_table(n: int, joints: int = 2, amp: float = 300.0, rate: float = 50.0, phase: float = 0.0) -> SetpointTable:
    """A smooth test gait of ``n`` samples, distinct per joint (µs)."""
    i = np.arange(n)[:, None]
    j = np.arange(joints)[None, :]
    pulses = np.rint(1500 + amp * np.sin(2 * np.pi * i / n + phase + j * np.pi / 3)).astype(int)
    names = tuple(f"joint{k + 1}" for k in range(joints))
    return SetpointTable(names, rate, pulses, (900,) * joints, (2100,) * joints, (1500,) * joints)


def write_header(table: SetpointTable, path: Path, crc: int | None = None, host_only: bool = False) -> Path:
    """The exporter's C header of ``table``; ``crc`` overrides its checksum.

    ``host_only`` skips the exporter's firmware checks, to make headers the
    firmware must refuse.
    """
    text = table_to_c_header(table, host_only=host_only)
    if crc is not None:
        text = re.sub(r"SYMFISH_TABLE_CRC16 0x[0-9a-f]+u", f"SYMFISH_TABLE_CRC16 0x{crc:04x}u", text)
    path.write_text(text)
    return path


def make(build: Path, header: Path, *targets: str) -> subprocess.CompletedProcess[str]:
    """Run the firmware Makefile into ``build`` with ``header`` as the table."""
    return subprocess.run(
        ["make", "-s", "-C", str(FIRMWARE), f"BUILD={build}", f"TABLE={header}", *targets],
        capture_output=True,
        text=True,
        timeout=300,
    )


def steady_widths(rec: SimRecord, joint: int, skip: int = 0) -> np.ndarray:
    """Pulse widths of ``joint`` rounded to whole µs, after ``skip`` pulses.

    simavr applies a compare-match edge after the instruction in flight, so
    while the CPU is awake an edge can be stamped up to 4 cycles (0.25 µs)
    late; while it sleeps the stamp is exact. Larger deviations fail here.
    """
    us = rec.pulses[joint][skip:, 1] / CYCLES_PER_US
    whole = np.rint(us)
    assert np.max(np.abs(us - whole), initial=0.0) <= 0.25, "width off the µs grid"
    return whole.astype(int)


def match_cyclic(widths: np.ndarray, column: np.ndarray) -> int:
    """Offset k with widths[i] == column[(k + i) % n] for all i, or -1."""
    n = len(column)
    for k in range(n):
        expect = column[(k + np.arange(len(widths))) % n]
        if np.array_equal(widths, expect):
            return k
    return -1


def wire_frames(stream: np.ndarray) -> list[tuple[object, int, int]]:
    """Decode a (cycle, byte) stream into (Frame, first cycle, last cycle)."""
    from symfish.link.protocol import FrameError, decode_frame

    out, buf, first = [], bytearray(), None
    for cycle, byte in stream.tolist():
        if byte == 0:
            if buf:
                try:
                    out.append((decode_frame(bytes(buf)), first, cycle))
                except FrameError:
                    pass
            buf, first = bytearray(), None
        else:
            first = cycle if first is None else first
            buf.append(byte)
    return out


def switch_point(widths: np.ndarray, old: np.ndarray, new: np.ndarray) -> int:
    """Index s where ``old`` (from sample 0) gives way to ``new`` (from sample 0).

    Returns -1 unless widths[:s] is the old table played from its start and
    widths[s:] the new one played from its start.
    """
    for s in range(1, len(widths)):
        tail = widths[s:]
        if np.array_equal(tail, new[np.arange(len(tail)) % len(new)]):
            head = widths[:s]
            return s if np.array_equal(head, old[np.arange(s) % len(old)]) else -1
    return -1


def wait_frames(board, n: int, timeout_s: float = 10.0):
    """Poll STATUS until ``n`` more servo frames have started; return the status.

    Waiting on the board's own frame counter instead of the wall clock keeps
    the tests right when a loaded host runs the simulation slower than real time.
    """
    import time

    start = board.status().frames
    deadline = time.monotonic() + timeout_s
    while True:
        status = board.status()
        if status.frames >= start + n:
            return status
        if time.monotonic() > deadline:
            raise AssertionError(f"only {status.frames - start} of {n} frames in {timeout_s} s")
        time.sleep(0.01)


def ramp_frames(rec: SimRecord, table: SetpointTable, skip: int = 0, upto: int | None = None) -> int:
    """Frames (after ``skip``) before every joint plays ``table`` from sample 0 to the end
    (or to pulse ``upto``).

    The board ramps to the first sample within its slew limit before it plays
    a table (at power-on, START and a swap while playing); -1 if the pulses
    are not a ramp followed by the table.
    """
    widths = [steady_widths(rec, j)[skip:upto] for j in range(table.joints)]
    n = min(len(w) for w in widths)
    for k in range(n - 1):
        idx = np.arange(n - k) % table.length
        if all(np.array_equal(w[k:n], table.pulses_us[idx, j]) for j, w in enumerate(widths)):
            return k
    return -1


def max_step(widths: np.ndarray) -> int:
    """Largest change of a pulse width from one frame to the next (µs)."""
    return int(np.max(np.abs(np.diff(np.asarray(widths, dtype=np.int64))), initial=0))


def board_steps(table: SetpointTable) -> np.ndarray:
    """The slew limit the firmware derives for a compiled-in table (its own largest step, >= 10)."""
    p = np.asarray(table.pulses_us, dtype=np.int64)
    return np.maximum(np.abs(np.roll(p, -1, axis=0) - p).max(axis=0), 10)


def status_after_reset(board, timeout_s: float = 10.0):
    """STATUS once the board answers again after a reset."""
    import time

    from symfish.infra.errors import LinkError

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            return board.status()
        except LinkError:
            if time.monotonic() > deadline:
                raise


def avr_size(elf) -> tuple[int, int]:
    """(flash bytes, static RAM bytes) of an ELF, from avr-size -A."""
    out = subprocess.run(["avr-size", "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    sec = {m[0]: int(m[1]) for m in re.findall(r"^(\.\w+)\s+(\d+)", out, re.M)}
    return (sec.get(".text", 0) + sec.get(".data", 0), sec.get(".data", 0) + sec.get(".bss", 0) + sec.get(".noinit", 0))


def recording_avrdude(tmp_path: Path, rc: int = 0, stderr: str = "") -> tuple[Path, Path]:
    """An executable that writes its arguments, one per line, to a log and exits ``rc``."""
    log, exe = tmp_path / "avrdude-argv.txt", tmp_path / "avrdude"
    exe.write_text(f"#!/bin/sh\nprintf '%s\\n' \"$@\" > '{log}'\nprintf '%s\\n' '{stderr}' >&2\nexit {rc}\n")
    exe.chmod(0o755)
    return exe, log
