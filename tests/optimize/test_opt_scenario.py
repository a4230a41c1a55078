"""Scenario files: every shipped one loads, builds and evaluates; bad ones give a ScenarioError naming the field."""

from __future__ import annotations

import re

import numpy as np
import pytest

from symfish.infra.errors import ScenarioError
from symfish.optimize import build_problem, load_scenario
from tests.helpers.optimize import OCP, scenario_text, write_scenario

SHIPPED = sorted(OCP.glob("*.toml"))


def test_the_paper_scenario_is_shipped_and_names_are_unique():
    assert "paper_p2p" in {p.stem for p in SHIPPED}
    names = [load_scenario(p).name for p in SHIPPED]
    assert len(set(names)) == len(names)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenario_loads_builds_and_evaluates(path):
    sc = load_scenario(path)
    for v in sc.variables:
        assert v.lower < v.upper and v.lower <= v.initial <= v.upper and v.scale > 0
    problem = build_problem(sc)
    lo, hi = problem.bounds()
    z0 = problem.initial()
    assert np.all(lo <= z0) and np.all(z0 <= hi)
    p = problem.parameters()
    out = [np.array(v).ravel() for v in problem.functions["objective"](z0, p)]
    g = np.array(problem.functions["constraints"](z0, p)).ravel()
    assert all(np.isfinite(v).all() for v in out) and np.isfinite(g).all()
    assert g.shape == problem.lbg.shape == problem.ubg.shape
    assert np.all(problem.lbg <= problem.ubg)
    # the named groups tile g exactly, in order, with unique names
    rows = [(grp.start, grp.stop) for grp in problem.groups]
    assert rows[0][0] == 0 and rows[-1][1] == g.size
    assert all(a[1] == b[0] for a, b in zip(rows, rows[1:], strict=False))
    assert len({grp.name for grp in problem.groups}) == len(problem.groups)


def _error(tmp_path, text: str) -> ScenarioError:
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    assert str(path) in str(exc.value)  # the file is named
    return exc.value


def _fields(err: ScenarioError) -> set[str]:
    return {p.field for p in err.problems}


def _drop_table(text: str, table: str) -> str:
    out, n = re.subn(rf"^\[{table}\]\n(?:(?!^\[).*\n?)*", "", text, flags=re.M)
    assert n == 1
    return out


BAD = {
    "unknown wave": (('wave = "lh-cubic"', 'wave = "lh-cubik"'), "scenario.wave"),
    "not a parameter of the family": (
        ("[variables]\n", "[variables]\nc9 = { lower = 0, upper = 1, initial = 0.5 }\n"),
        "variables.c9",
    ),
    "lower equals upper": (
        ("c3 = { lower = 0.0, upper = 1.0,", "c3 = { lower = 1.0, upper = 1.0,"),
        "variables.c3.upper",
    ),
    "lower above upper": (
        ("k = { lower = 5.0, upper = 30.0,", "k = { lower = 31.0, upper = 30.0,"),
        "variables.k.upper",
    ),
    "initial outside bounds": (("initial = 13.96", "initial = 31.0"), "variables.k.initial"),
    "bad objective": (('objective = "path-length"', 'objective = "shortest"'), "scenario.objective"),
    "bad kind": (('kind = "point-to-point"', 'kind = "p2p"'), "scenario.kind"),
    "bad envelope": (('envelope = "torque-speed"', 'envelope = "round"'), "limits.envelope"),
    "unknown key": (("torque_scale = 1.0", "torque_scael = 1.0"), "limits.torque_scael"),
    "unknown variable key": (
        ("initial = 1.1, scale = 2.0", "initial = 1.1, scale = 2.0, step = 0.1"),
        "variables.f.step",
    ),
    "torque scale out of range": (("torque_scale = 1.0", "torque_scale = 0.0"), "limits.torque_scale"),
    "non-positive scale": (("initial = 4.0, scale = 8.0", "initial = 4.0, scale = -8.0"), "variables.gain.scale"),
    "more tail beats than the discretisation has periods": (
        ("tail_beats = { lower = 2.0, upper = 8.0,", "tail_beats = { lower = 2.0, upper = 9.0,"),
        "variables.tail_beats",
    ),
    "too few steps": (("steps_per_period = 8 ", "steps_per_period = 2 "), "discretisation.steps_per_period"),
    "unknown model": (('model = "paper_fish"', 'model = "no_such_fish"'), "scenario.model"),
    "bad start point": (("position_m = [0.5, 0.0297]", "position_m = [0.5]"), "start.position_m"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_field_is_named(tmp_path, case):
    (old, new), field = BAD[case]
    err = _error(tmp_path, scenario_text((old, new)))
    assert field in _fields(err), err
    assert field in str(err)


@pytest.mark.parametrize("table", ["limits", "variables", "discretisation", "scenario", "target"])
def test_missing_table_is_named(tmp_path, table):
    err = _error(tmp_path, _drop_table(scenario_text(), table))
    assert table in _fields(err)
    assert "missing" in str(err)


def test_periodic_scenario_needs_no_target(tmp_path):
    text = _drop_table(scenario_text(('kind = "point-to-point"', 'kind = "periodic"')), "target")
    path = tmp_path / "periodic.toml"
    path.write_text(text, encoding="utf-8")
    assert load_scenario(path).target_m is None


def test_every_problem_is_reported_at_once(tmp_path):
    text = scenario_text(
        ('objective = "path-length"', 'objective = "shortest"'),
        ("initial = 13.96", "initial = 31.0"),
        ("c3 = { lower = 0.0, upper = 1.0,", "c3 = { lower = 1.0, upper = 1.0,"),
        ('envelope = "torque-speed"', 'envelope = "round"'),
        ("time_weight = 0.01", "time_wieght = 0.01"),
    )
    err = _error(tmp_path, text.replace("[variables]\n", "[variables]\nc9 = 1.0\n"))
    expected = {
        "scenario.objective",
        "variables.k.initial",
        "variables.c3.upper",
        "limits.envelope",
        "discretisation.time_wieght",
        "variables.c9",
    }
    assert expected <= _fields(err), err
    assert f"{len(err.problems)} problem(s)" in str(err)
    for field in expected:
        assert field in str(err)


def test_invalid_toml(tmp_path):
    err = _error(tmp_path, scenario_text(("[limits]", "[limits")))
    assert "not a valid TOML" in str(err)


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(ScenarioError, match="cannot read scenario file") as exc:
        load_scenario(path)
    assert str(path) in str(exc.value)


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'[scenario]\nname = "caf\xe9"\n')  # latin-1 é
    with pytest.raises(ScenarioError, match="not a valid TOML"):
        load_scenario(path)


def test_fixed_parameter_is_not_a_variable(tmp_path):
    path = write_scenario(
        tmp_path, "fixed_c1", ("c1 = { lower = 0.0, upper = 0.05, initial = 0.002, scale = 0.05 }", "c1 = 0.002")
    )
    sc = load_scenario(path)
    assert sc.fixed == {"c1": 0.002}
    assert "c1" not in [v.name for v in sc.variables]


@pytest.mark.parametrize("headings", ['[0.0, "0.3", -0.3]', "[0.0, 7.0]", "[]", "0.3"])
def test_bad_start_headings_are_named(tmp_path, headings):
    err = _error(tmp_path, scenario_text(("headings_rad = [0.0, 0.3, -0.3]", f"headings_rad = {headings}")))
    assert "start.headings_rad" in _fields(err)


TAIL_BEATS = "tail_beats = { lower = 2.0, upper = 8.0, initial = 6.0, scale = 8.0 }"


@pytest.mark.parametrize("swim", ["", TAIL_BEATS + "\nduration_s = 6.0"], ids=["neither", "both"])
def test_point_to_point_needs_exactly_one_swim_length(tmp_path, swim):
    err = _error(tmp_path, scenario_text((TAIL_BEATS, swim)))
    assert "variables" in _fields(err)
    assert "exactly one of tail_beats, duration_s" in str(err)


def test_a_fixed_duration_replaces_the_tail_beats(tmp_path):
    sc = load_scenario(write_scenario(tmp_path, "fixed_t", (TAIL_BEATS, "duration_s = 6.0")))
    problem = build_problem(sc)
    assert "tail_beats" not in problem.names and sc.fixed["duration_s"] == 6.0
    assert float(problem.functions["objective"](problem.initial(), problem.parameters())[3]) == 6.0


def test_calibrated_scenario_swims_the_identified_water():
    """ocp/srl_cruise_calibrated.toml points at the model `symfish identify` wrote; its optimiser's
    rollout takes the identified coefficients (NLP parameters), not the bundled model's typical ones."""
    import tomllib

    from symfish.model import load_model
    from symfish.water.hydro import coefficient_names, default_coefficients

    sc = load_scenario(OCP / "srl_cruise_calibrated.toml")
    calibrated = OCP / "models" / "srl_tendon_fish-calibrated.toml"
    provenance = tomllib.loads(calibrated.read_text(encoding="utf-8"))["provenance"]
    assert sc.model.sha256 == load_model(calibrated).sha256
    assert provenance["calibrated_from"] == "srl_tendon_fish.toml"
    fitted = dict(zip(provenance["fitted"], provenance["values"], strict=True))
    problem = build_problem(sc)
    coef = dict(zip(problem.coefficient_names, problem.parameters()[5:], strict=True))
    assert coef == pytest.approx(fitted, rel=1e-12)
    bundled = load_model("srl_tendon_fish")  # uncalibrated (its term set's defaults): other values
    plain = dict(zip(coefficient_names(bundled), default_coefficients(bundled), strict=True))
    assert not np.allclose([plain[k] for k in coef], list(coef.values()))
