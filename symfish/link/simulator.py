"""Run the firmware in simavr through the harness of codegen/firmware/sim.

:func:`run_sim` runs an ELF for a stretch of simulated time as fast as the
host allows; :class:`SimulatedBoard` runs it in real time behind a
pseudo-terminal, so :class:`~symfish.link.board.Board` (the real
``serial.Serial``) can talk to it exactly as to an Arduino. Both return a
:class:`SimRecord`: servo pulse edges and UART bytes stamped in CPU cycles.
"""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO

import numpy as np

from symfish.infra.errors import LinkError

__all__ = ["F_CPU_HZ", "SimRecord", "parse_record", "run_sim", "SimulatedBoard"]

F_CPU_HZ = 16_000_000


@dataclass
class SimRecord:
    """What the harness saw. Times in CPU cycles at ``f_cpu_hz``.

    ``pulses[j]`` is an (n, 2) int array of (rise cycle, width in cycles) for
    joint j; ``tx``/``rx`` are (n, 2) arrays of (cycle, byte) the firmware
    sent / received; ``resets`` an (n, 2) array of (cycle, MCUSR after the
    reset) for every MCU reset (watchdog, or :meth:`SimulatedBoard.reset`).
    Cycles count from power-on, across resets.
    """

    pulses: dict[int, np.ndarray] = field(default_factory=dict)
    tx: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    rx: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    resets: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    end_cycle: int = 0
    f_cpu_hz: int = F_CPU_HZ

    def widths_us(self, joint: int) -> np.ndarray:
        """Pulse widths of ``joint`` in µs (float)."""
        return self.pulses.get(joint, np.zeros((0, 2)))[:, 1] / (self.f_cpu_hz / 1e6)

    def rises_s(self, joint: int) -> np.ndarray:
        """Rising-edge times of ``joint`` in simulated seconds."""
        return self.pulses.get(joint, np.zeros((0, 2)))[:, 0] / self.f_cpu_hz


def parse_record(text: str, f_cpu_hz: int = F_CPU_HZ) -> SimRecord:
    """Parse the harness output (``P``/``T``/``R``/``X`` lines, ``# end`` last)."""
    pulses: dict[int, list[tuple[int, int]]] = {}
    streams: dict[str, list[tuple[int, int]]] = {"T": [], "R": [], "X": []}
    end = -1
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "P":
            pulses.setdefault(int(parts[1]), []).append((int(parts[2]), int(parts[3])))
        elif parts[0] in streams:
            streams[parts[0]].append((int(parts[1]), int(parts[2], 16)))
        elif line.startswith("# end"):
            end = int(line.split("cycle=")[1].split()[0])
    if end < 0:
        raise LinkError("simavr harness output has no '# end' line: did it crash?")
    return SimRecord(
        pulses={j: np.array(v, dtype=np.int64).reshape(-1, 2) for j, v in pulses.items()},
        tx=np.array(streams["T"], dtype=np.int64).reshape(-1, 2),
        rx=np.array(streams["R"], dtype=np.int64).reshape(-1, 2),
        resets=np.array(streams["X"], dtype=np.int64).reshape(-1, 2),
        end_cycle=end,
        f_cpu_hz=f_cpu_hz,
    )


def _check(harness: Path, elf: Path) -> None:
    for p, what in (
        (harness, "simavr harness (make -C codegen/firmware harness)"),
        (elf, "firmware ELF (make -C codegen/firmware)"),
    ):
        if not Path(p).is_file():
            raise LinkError(f"{what} not found at {p}")


def _eeprom_args(eeprom: Path | None) -> list[str]:
    return [] if eeprom is None else ["-e", str(eeprom)]


def run_sim(harness: Path, elf: Path, mcu: str, seconds: float, eeprom: Path | None = None) -> SimRecord:
    """Run ``elf`` for ``seconds`` of simulated time, no UART input.

    ``eeprom``: a file holding the MCU's EEPROM across runs (loaded at
    power-on if it exists, saved when the run ends).
    """
    _check(harness, elf)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "record.txt"
        cmd = [str(harness), "-m", mcu, "-t", str(seconds), "-o", str(out), *_eeprom_args(eeprom), str(elf)]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            raise LinkError(f"simavr harness failed ({proc.returncode}): {proc.stderr.strip()}")
        return parse_record(out.read_text())


class SimulatedBoard:
    """The firmware running in simavr in real time behind a pty (``.port``).

    Use as a context manager; after exit, ``.record`` holds the
    :class:`SimRecord` of the whole run. ``max_seconds`` bounds the run.
    ``eeprom``: a file holding the EEPROM across runs: each run is a power-on
    with that EEPROM, and leaving the context is a power cut that saves it as
    it is at that moment (e.g. in the middle of a write).
    """

    def __init__(
        self, harness: Path, elf: Path, mcu: str, max_seconds: float = 60.0, eeprom: Path | None = None
    ) -> None:
        _check(harness, elf)
        self.harness, self.elf, self.mcu, self.max_seconds = harness, elf, mcu, max_seconds
        self.eeprom = eeprom
        self.port = ""
        self.record: SimRecord | None = None
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        self._proc: subprocess.Popen[str] | None = None
        self._err: IO[str] | None = None

    def __enter__(self) -> SimulatedBoard:
        self._tmp = tempfile.TemporaryDirectory()
        out = os.path.join(self._tmp.name, "record.txt")
        self._err = open(os.path.join(self._tmp.name, "stderr.txt"), "w+")  # noqa: SIM115
        cmd = [
            str(self.harness),
            "-m",
            self.mcu,
            "-t",
            str(self.max_seconds),
            "-p",
            "-o",
            out,
            *_eeprom_args(self.eeprom),
            str(self.elf),
        ]
        self._proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=self._err, text=True)
        assert self._proc.stdout is not None
        for line in self._proc.stdout:
            if line.startswith("PTY "):
                self.port = line.split(None, 1)[1].strip()
                break
        self._proc.stdout.close()
        if not self.port:
            self._proc.kill()
            self._proc.wait()
            self._err.seek(0)
            raise LinkError(f"simavr harness gave no pty: {self._err.read().strip()}")
        return self

    def reset(self) -> None:
        """Pull the board's reset pin (an external reset, as its reset button).

        The simulation goes on in real time behind the same pty; the reset is
        logged in :attr:`SimRecord.resets`.
        """
        if self._proc is None or self._proc.poll() is not None:
            raise LinkError("the simulated board is not running")
        self._proc.send_signal(signal.SIGUSR1)

    def __exit__(self, t: type[BaseException] | None, e: BaseException | None, tb: TracebackType | None) -> None:
        assert self._proc is not None and self._tmp is not None
        if self._proc.poll() is None:
            self._proc.send_signal(signal.SIGTERM)
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        out = Path(self._tmp.name) / "record.txt"
        try:
            self.record = parse_record(out.read_text()) if out.exists() else None
        finally:
            if self._err is not None:
                self._err.close()
            self._tmp.cleanup()
