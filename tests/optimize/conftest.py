"""Session fixtures: the paper scenario built, compiled and solved once per test session.

The compile cache is private to the session (``tests/conftest.py``), so the
first solver build compiles (~5 s); everything else reuses it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from symfish.optimize import build_problem, build_solver, load_scenario, solve_problem
from symfish.optimize.run import baseline_path

OCP = Path(__file__).resolve().parents[2] / "ocp"
PAPER = OCP / "paper_p2p.toml"
STRAIGHT_M = 0.482765046  #: |(0.9, 0.3) − (0.5, 0.0297)|, the shortest possible path (m)


def scenario_text(*replacements: tuple[str, str], source: Path = PAPER) -> str:
    """The text of ``source`` with each ``(old, new)`` replaced; every ``old`` must occur once."""
    text = source.read_text(encoding="utf-8")
    for old, new in replacements:
        assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times in {source.name}"
        text = text.replace(old, new)
    return text


def write_scenario(folder: Path, name: str, *replacements: tuple[str, str]) -> Path:
    """A copy of paper_p2p under ``folder`` with its name changed to ``name`` and edits applied."""
    path = folder / f"{name}.toml"
    path.write_text(scenario_text(('name = "paper_p2p"', f'name = "{name}"'), *replacements), encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def problem():
    return build_problem(load_scenario(PAPER))


@pytest.fixture(scope="session")
def solver(problem):
    return build_solver(problem)


@pytest.fixture(scope="session")
def optimum(problem, solver):
    """The optimum from the scenario's initial guess (the paper's coefficients)."""
    return solve_problem(problem, solver=solver)


@pytest.fixture(scope="session")
def baseline(problem):
    """(path length m, COM samples) of the paper's coefficients swum to the target at 1 ms."""
    return baseline_path(problem)
