"""The point-to-point study as aligned text: one row per family, failures in their rows.

:func:`format_table` prints symfish's values beside the paper's (paper fish
only), a row per family — a failed family (or a failed baseline) in its row
with the reason, the time and the state — the baseline the indices compare
with, and a note for each family that swam another's motion exactly
(:mod:`symfish.studies.p2p_notes`).
"""

from __future__ import annotations

from symfish.studies.p2p_notes import notes

__all__ = ["format_table", "baseline_line"]


def baseline_line(study) -> str:  # noqa: ANN001 - a P2PStudy (symfish.studies.p2p imports this module)
    """What the performance indices (PI%, PIt%) compare with, and how that swim went."""
    name = study.baseline
    if name is None:
        return "baseline: none (no performance indices)"
    if name not in study.swims:
        return f"baseline: {name} — its swim failed (row above): no performance indices"
    r, ok = study.swims[name], study.arrived.get(name, False)
    how = f"arrived in {r.t[-1]:.2f} s" if ok else f"did not arrive in {r.t[-1]:.2f} s: no indices"
    return f"baseline (PI%, PIt%): {name}, {how}"


def format_table(study) -> str:  # noqa: ANN001 - a P2PStudy
    """The table as aligned text (module docstring)."""
    paper = any(r.paper_deviation_percent is not None or r.paper_pi_percent is not None for r in study.rows)
    cols = [("dev%", "deviation_percent")] + ([("paper%", "paper_deviation_percent")] if paper else [])
    cols += [("PI%", "pi_percent")] + ([("paperPI", "paper_pi_percent")] if paper else [])
    cols += [("PIt%", "pi_time_percent")]
    head = (
        f"{'family':22s} {'arr':>3s} {'t(s)':>6s} {'path(m)':>8s} "
        + " ".join(f"{c:>7s}" for c, _ in cols)
        + f" {'E(J)':>7s} {'cruise':>7s}"
    )
    lines = [head]
    for r in study.rows:
        if r.failure is not None:
            lines.append(f"{r.family:22s} {'n':>3s} {r.time_s:6.2f} FAILED: {r.failure}")
            continue
        v = [_cell(getattr(r, name)) for _, name in cols]
        lines.append(
            f"{r.family:22s} {'y' if r.arrived else 'n':>3s} {r.time_s:6.2f} "
            f"{r.path_length_m:8.4f} {' '.join(v)} {r.energy_J:7.3f} "
            f"{_cell(r.cruise_speed_m_s, '7.4f')}"
        )
    lines.append(baseline_line(study))
    lines.append(
        "cruise: the steady speed (m/s), shown only where the swim reached steady "
        "swimming; a manoeuvre makes no steady claim"
    )
    return "\n".join(lines + notes(study.swims))  # families that swam one motion under two names


def _cell(x: float | None, fmt: str = "7.2f") -> str:
    return f"{x:{fmt}}" if x is not None else "      -"
