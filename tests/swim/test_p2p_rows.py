"""Independent rows in `p2p`: one family's (or the baseline's) failure is its row, never the others'."""

from __future__ import annotations

import csv

import symfish.studies.p2p as p2p
from symfish.cli import main
from symfish.studies.p2p import BASELINE, SwimFailed, format_table, run_p2p

ARGS = ["p2p", "--families", "lh-cubic", "--max-time", "3", "--dt", "0.004"]


def _baseline_pitches_over(monkeypatch):
    """Issue 21: the baseline sine, not asked for, pitched past 85° and took lh-cubic's row with it."""
    real = p2p._swim

    def swim(family, *a, **k):
        if family == BASELINE:
            raise SwimFailed(
                "the swim of fish pitched to 85.3° at t = 1.23 s, beyond ±85°; state at t = 1.23 s: q = [0 0 0]",
                1.22,
                0.4,
            )
        return real(family, *a, **k)

    monkeypatch.setattr(p2p, "_swim", swim)


def test_a_failed_baseline_is_a_row_and_keeps_the_family(monkeypatch, tmp_path, capsys):
    _baseline_pitches_over(monkeypatch)
    out = tmp_path / "p"
    assert main([*ARGS, "--out", str(out)]) == 1  # some swim failed
    text = capsys.readouterr().out
    assert f"baseline: {BASELINE} — its swim failed" in text
    assert "pitched to 85.3° at t = 1.23 s" in text and "1 swim(s) failed: oscillating-sine" in text
    rows = {r["family"]: r for r in csv.DictReader(open(out / "p2p.csv"))}
    assert set(rows) == {"lh-cubic", BASELINE}
    assert rows["lh-cubic"]["failure"] == "" and float(rows["lh-cubic"]["path_length_m"]) > 0
    assert rows["lh-cubic"]["pi_percent"] == ""  # nothing to compare with
    assert "baseline swim failed" in rows[BASELINE]["failure"] and rows[BASELINE]["time_s"] == "1.22"


def test_a_failed_family_keeps_the_others(monkeypatch):
    real = p2p._swim

    def swim(family, *a, **k):
        if family == "lh-quadratic":
            raise SwimFailed("diverged at t = 0.5 s (non-finite state)", 0.49, 0.3)
        return real(family, *a, **k)

    monkeypatch.setattr(p2p, "_swim", swim)
    s = run_p2p(("lh-quadratic", "lh-cubic"), max_time_s=3.0, dt_s=4e-3)
    assert [r.family for r in s.rows] == ["lh-quadratic", "lh-cubic"]
    assert s.row("lh-quadratic").failure and s.row("lh-cubic").failure is None
    assert s.row("lh-cubic").pi_percent is None or isinstance(s.row("lh-cubic").pi_percent, float)
    assert s.best().family == "lh-cubic" and "FAILED: swim failed: diverged" in format_table(s)


def test_no_baseline_no_indices():
    s = run_p2p(("lh-cubic",), max_time_s=3.0, dt_s=4e-3, baseline=None)
    assert list(s.swims) == ["lh-cubic"] and s.rows[0].pi_percent is None
    assert "baseline: none" in format_table(s)
