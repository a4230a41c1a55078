"""Fixtures of the firmware tests: one session-wide build of everything."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from symfish.export.table import SetpointTable
from tests.helpers.firmware import make, require, sine_table, write_header

SIMAVR_HEADER = "/usr/include/simavr/sim_avr.h"


@dataclass(frozen=True)
class Build:
    """A firmware build: ELFs per MCU, the harness, and the compiled table."""

    dir: Path
    table: SetpointTable

    def elf(self, mcu: str, notable: bool = False) -> Path:
        return self.dir / mcu / ("symfish-notable.elf" if notable else "symfish.elf")

    @property
    def harness(self) -> Path:
        return self.dir / "host" / "harness"


@pytest.fixture(scope="session")
def fw(tmp_path_factory: pytest.TempPathFactory) -> Build:
    """Both MCUs (with and without table) and the simavr harness, built once."""
    require(["make", "avr-gcc", "avr-size", "gcc"], [SIMAVR_HEADER])
    root = tmp_path_factory.mktemp("fw")
    table = sine_table(50)
    header = write_header(table, root / "table.h")
    proc = make(root / "build", header, "all")
    assert proc.returncode == 0, proc.stderr
    return Build(root / "build", table)
