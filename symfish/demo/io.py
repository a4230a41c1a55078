"""What the demo's stages are given: the options of one run and the front end they report through.

:class:`DemoIO` is how a stage says what it found without knowing where it goes:
the command line shows titles as rules, library results (a checked gait, a
setpoint table, an optimisation report) as its tables and a long step as a
spinner; :class:`PlainIO` prints plain lines, for a notebook or a log.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

__all__ = ["DemoOptions", "DemoIO", "PlainIO", "STYLES"]

STYLES = (None, "note", "warning", "error")  #: what a line is: plain, a note, a warning, a failure


@dataclass(frozen=True)
class DemoOptions:
    """One demo run: the output folder, the model (a bundled name or a file), quick (test) mode, and
    the wave options of stage 2 (family, SI parameters, wavelength in body lengths, frequency Hz,
    wave number rad/m: :func:`symfish.waves.wave_for`'s)."""

    out: Path
    model: str = "paper_fish"
    quick: bool = False
    wave_family: str | None = None
    wave_params: dict[str, float] = field(default_factory=dict)
    wavelength_L: float | None = None
    f_hz: float | None = None
    k_rad_m: float | None = None


class DemoIO(Protocol):
    """Where a stage reports: titles, plain lines (``style`` one of :data:`STYLES`), library
    results to show, files written, and long steps. ``live``: whether what a stage shows while it
    works (a progress bar) is seen; False for a report kept to be shown later."""

    live: bool

    def title(self, text: str) -> None: ...

    def say(self, text: str, style: str | None = None) -> None: ...

    def show(self, result: object) -> None: ...

    def files(self, paths: list[Path]) -> list[Path]: ...

    def step(self, what: str, spinner: bool = True) -> contextlib.AbstractContextManager[None]: ...


class PlainIO:
    """A :class:`DemoIO` that prints plain lines (``print`` or any ``write`` of one line)."""

    live = True

    def __init__(self, write=print) -> None:  # noqa: ANN001 - a callable taking one str
        self.write = write

    def title(self, text: str) -> None:
        self.write(f"== {text} ==")

    def say(self, text: str, style: str | None = None) -> None:
        self.write(f"{style}: {text}" if style else text)

    def show(self, result: object) -> None:
        """A result's own text: a checked gait's servo-check report, a table's notes, else its kind."""
        report = getattr(getattr(result, "check", None), "report", None)
        if callable(report):
            self.write(report())
        elif isinstance(getattr(result, "notes", None), tuple | list):
            for note in result.notes:
                self.write(note)
        else:
            self.write(type(result).__name__)

    def files(self, paths: list[Path]) -> list[Path]:
        self.write("files: " + ", ".join(str(p) for p in paths))
        return paths

    @contextlib.contextmanager
    def step(self, what: str, spinner: bool = True) -> Iterator[None]:
        t0 = time.perf_counter()
        self.write(f"{what} …")
        yield
        self.write(f"{what}: done in {time.perf_counter() - t0:.1f} s")
