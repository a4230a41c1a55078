"""Term-set selection by leave-one-out: the score, the bound rule, and a clean refusal of too few recordings."""

from __future__ import annotations

import pytest

from symfish.identify.crossval import TERM_SETS, HeldOut, SetResult, TermSet, crossval, selected
from symfish.infra.errors import IdentifyError
from symfish.model import load_model
from symfish.water.catalogue import FRICTION_LAWS, OPTIONAL


def _result(name: str, errors: list[float], bound: bool = False) -> SetResult:
    r = SetResult(TermSet(name, "laminar"))
    for i, e in enumerate(errors):
        r.held_out.append(
            HeldOut(f"r{i}", 0.1, 0.1 * (1 + e / 100), {}, ("drag",) if bound and i == 0 else (), "converged", 0.0)
        )
    return r


def test_the_selected_set_has_the_least_held_out_error_among_those_off_their_bounds() -> None:
    a, b, c = _result("a", [5, -5, 5]), _result("b", [1, -1, 1], bound=True), _result("c", [8, 8, -8])
    assert a.mean_abs_error_pct == pytest.approx(5.0) and b.fits_on_a_bound == 1
    assert a.mean_abs_error_m_s == pytest.approx(0.005)
    assert selected([a, b, c]) is a  # b is better but ends on a bound: a defect, not a result
    assert selected([b]) is b  # when every set has one, the least error


def test_candidate_sets_name_known_terms() -> None:
    assert len({t.name for t in TERM_SETS}) == len(TERM_SETS)
    for t in TERM_SETS:
        assert t.friction_law in FRICTION_LAWS and all(n in OPTIONAL for n in t.terms)


def test_leave_one_out_needs_three_recordings(tmp_path) -> None:
    with pytest.raises(IdentifyError) as err:
        crossval(load_model("srl_tendon_fish"), [tmp_path / "a.csv", tmp_path / "b.csv"], 60.0, None, (0, 1))
    assert "--markers" in str(err.value) and "three" in str(err.value)


def test_band_coverage_counts_the_held_out_speeds_inside_their_bands() -> None:
    r = SetResult(TermSet("x", "laminar"))
    r.held_out.append(HeldOut("a", 0.10, 0.11, {}, (), "converged", 0.0, 0.09, 0.12))  # covers
    r.held_out.append(HeldOut("b", 0.10, 0.13, {}, (), "converged", 0.0, 0.12, 0.14))  # misses
    assert [h.covered for h in r.held_out] == [True, False] and r.band_coverage == 0.5
    assert _result("n", [1.0]).band_coverage is None  # no band: no coverage
