"""Helpers of the optimisation tests: the shipped scenarios and edited copies of paper_p2p."""

from __future__ import annotations

from pathlib import Path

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
