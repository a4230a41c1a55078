"""The one exception hierarchy of symfish.

Every error a user can meet is a :class:`SymfishError`. Instances carry the
diagnostics needed to fix the input: the file and field, the offending value
and the allowed limit, or the solver status. Library code raises these instead
of letting a bare ``KeyError``/``ZeroDivisionError``/``RuntimeError`` escape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = [
    "BadValue",
    "SymfishError",
    "ModelError",
    "DerivationError",
    "CompileError",
    "WaveError",
    "GaitError",
    "SimulationError",
    "SolverError",
    "ScenarioError",
    "ExportError",
    "LinkError",
    "MissingBackendError",
    "MarkerError",
    "IdentifyError",
]


@dataclass(frozen=True)
class BadValue:
    """One thing wrong with an input: where, what was found, what is allowed."""

    field: str
    value: Any
    allowed: str
    file: str | None = None

    def __str__(self) -> str:
        where = f"{self.file}: " if self.file else ""
        return f"{where}{self.field} = {self.value!r}: {self.allowed}"


class SymfishError(Exception):
    """Base class of every symfish error.

    Parameters
    ----------
    message:
        A sentence a user can act on.
    problems:
        Zero or more :class:`BadValue` records, when the error collects several
        (a model file is validated whole and reports all of them at once).
    """

    def __init__(self, message: str, problems: list[BadValue] | None = None) -> None:
        self.message = message
        self.problems: list[BadValue] = list(problems or [])
        super().__init__(self._render())

    def _render(self) -> str:
        if not self.problems:
            return self.message
        lines = [self.message] + [f"  - {p}" for p in self.problems]
        return "\n".join(lines)


class ModelError(SymfishError):
    """A fish model file is missing, unreadable or invalid."""


class DerivationError(SymfishError):
    """The symbolic derivation cannot proceed (e.g. an unknown expression)."""


class CompileError(SymfishError):
    """Compiling generated C or loading a compiled library failed."""


class WaveError(SymfishError):
    """A body-wave family or one of its parameters is invalid."""


class GaitError(SymfishError):
    """Inverse kinematics or gait generation failed."""


class SimulationError(SymfishError):
    """A simulation diverged or produced non-finite values."""


class SolverError(SymfishError):
    """An optimisation did not reach a feasible optimum.

    ``status`` is the solver's own return status; ``violations`` maps each
    violated constraint name to the amount by which it is violated.
    """

    def __init__(
        self,
        message: str,
        status: str | None = None,
        violations: dict[str, float] | None = None,
        problems: list[BadValue] | None = None,
    ) -> None:
        self.status = status
        self.violations = dict(violations or {})
        extra = []
        if status is not None:
            extra.append(f"solver status: {status}")
        for name, amount in self.violations.items():
            extra.append(f"{name} violated by {amount:.6g}")
        full = message if not extra else message + " (" + "; ".join(extra) + ")"
        super().__init__(full, problems)


class ScenarioError(SymfishError):
    """An optimisation scenario file is missing or invalid."""


class ExportError(SymfishError):
    """A setpoint table cannot be exported (e.g. a setpoint out of limits)."""


class LinkError(SymfishError):
    """The serial link to a board failed (port, timeout, rejection)."""


class MissingBackendError(SymfishError):
    """An optional backend (Pinocchio, MuJoCo, Dask, a compiler) is missing."""


class MarkerError(SymfishError):
    """A tracked-marker recording is unreadable or invalid (file, row, column in the message)."""


class IdentifyError(SymfishError):
    """A model cannot be identified from, or used to predict, the given recordings."""
