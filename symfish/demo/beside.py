"""Demo stages that run beside the others: in one more process, their report recorded, then replayed.

The demo's stages are independent (each reads the bundled files and writes its own
folder), and most of them use one core. :func:`start_beside` starts a process
that runs some stages, in order, while the others run in this one; each of its
stages reports to a :class:`RecordedIO`, and when the demo reaches that stage
its report is replayed, in stage order, through the front end's own
:class:`~symfish.demo.io.DemoIO` (:func:`replay`). A stage run beside must
report only what pickles (lines, file paths: not a compiled function). The
process is spawned, not forked: it starts from a clean interpreter, whatever
threads or libraries this one holds.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from symfish.demo.io import DemoIO, DemoOptions
from symfish.infra.errors import SymfishError

__all__ = ["RecordedIO", "Recording", "replay", "run_recorded", "start_beside"]


class RecordedIO:
    """A :class:`~symfish.demo.io.DemoIO` that keeps what a stage reports, to be replayed later.

    ``live`` is False: a stage shows no progress bar of its own (nobody would see it).
    """

    live = False

    def __init__(self) -> None:
        self.events: list[tuple] = []

    def title(self, text: str) -> None:
        self.events.append(("title", text))

    def say(self, text: str, style: str | None = None) -> None:
        self.events.append(("say", text, style))

    def show(self, result: object) -> None:
        self.events.append(("show", result))

    def files(self, paths: list[Path]) -> list[Path]:
        self.events.append(("files", list(paths)))
        return paths

    @contextlib.contextmanager
    def step(self, what: str, spinner: bool = True) -> Iterator[None]:
        t0 = time.perf_counter()
        yield
        self.events.append(("step", what, time.perf_counter() - t0))


@dataclass(frozen=True)
class Recording:
    """One stage run beside: its name, what it reported, its files and its error (None: finished)."""

    name: str
    events: list[tuple] = field(default_factory=list)
    files: tuple[Path, ...] = ()
    error: str | None = None


def run_recorded(stage: Callable[[DemoOptions, DemoIO], list[Path]], options: DemoOptions) -> Recording:
    """Run ``stage`` on ``options`` with a :class:`RecordedIO` (a SymfishError is recorded)."""
    io = RecordedIO()
    try:
        files = tuple(stage(options, io))
    except SymfishError as exc:
        return Recording(stage.__name__, io.events, (), str(exc))
    return Recording(stage.__name__, io.events, files)


def replay(recording: Recording, io: DemoIO) -> None:
    """Report ``recording``'s events through ``io``, in the order the stage made them."""
    for kind, *args in recording.events:
        if kind == "step":
            what, seconds = args
            io.say(f"{what}: done in {seconds:.1f} s (beside the stages before it)")
        elif kind == "files":
            io.files(args[0])
        else:
            getattr(io, kind)(*args)


def start_beside(
    stages: Sequence[Callable[[DemoOptions, DemoIO], list[Path]]], options: DemoOptions
) -> tuple[dict[str, Future], ProcessPoolExecutor | None]:
    """Start ``stages`` (in order) in one spawned process: their futures by stage name, and the pool
    to shut down (None and no futures when ``stages`` is empty)."""
    if not stages:
        return {}, None
    pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"))
    return {stage.__name__: pool.submit(run_recorded, stage, options) for stage in stages}, pool
