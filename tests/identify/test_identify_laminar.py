"""Identifiability of the laminar (Blasius) friction law's coefficient on synthetic data, and its calibrated file."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from symfish.identify.calibrated import calibrated_text
from symfish.identify.fit import LAMINAR_FRICTION_BOUNDS, coefficient_bounds, identify
from symfish.identify.replay import build_replay
from symfish.model import load_model, parse_model
from symfish.water.skin_friction import with_friction_law
from tests.helpers.identify import FPS, synthetic_case

TRUE_LAMINAR = np.array([1.0, 2.4, 6.0, 0.8])  #: friction = 6 × Blasius' flat-plate value


@pytest.fixture(scope="module")
def laminar():
    model = with_friction_law(load_model("paper_fish"), "laminar")
    replay = build_replay(model, FPS, order=1, substeps=2, compiled=False)
    return model, replay


def test_laminar_friction_multiple_is_recovered_within_2_percent(laminar, tmp_path):
    model, replay = laminar
    assert model.water.friction_law == "laminar" and model.water.friction_coefficient == 1.0
    assert coefficient_bounds("friction", model) == LAMINAR_FRICTION_BOUNDS
    cases = [
        synthetic_case(replay, tmp_path, "slow", 0.9, 0.0015, 1, 3, TRUE_LAMINAR),
        synthetic_case(replay, tmp_path, "fast", 1.6, 0.0015, 2, 3, TRUE_LAMINAR),
    ]
    start = TRUE_LAMINAR.copy()
    start[2] = 1.0  # from the smooth flat plate; the others known
    fit = identify(replay, cases, fit=("friction",), start=start)
    assert fit.values[0] == pytest.approx(TRUE_LAMINAR[2], rel=0.02)
    assert fit.status.startswith("converged")
    text = calibrated_text(model, fit, {"slow.csv": "0" * 64, "fast.csv": "1" * 64}, when="2026-01-01T00:00:00Z")
    # the input file's own SHA-256 (written with a ":friction_law=laminar" suffix before the fix)
    assert f'calibrated_from_sha256 = "{load_model("paper_fish").sha256}"' in text
    back = parse_model(tomllib.loads(text))  # the law is written with its coefficient
    assert back.water.friction_law == "laminar"
    assert back.water.friction_coefficient == pytest.approx(fit.values[0], rel=1e-12)


def test_bounds_given_by_name_replace_the_records_range(laminar, tmp_path):
    """A diagnosis fit (bench_identify's ``unbounded`` line) boxes a coefficient by name: the data push
    friction (true 6 × Blasius) to the top of a [3, 4] box, and the warning names it."""
    model, replay = laminar
    cases = [synthetic_case(replay, tmp_path, "slow", 0.9, 0.0015, 1, 3, TRUE_LAMINAR)]
    start = TRUE_LAMINAR.copy()
    start[2] = 3.5
    fit = identify(replay, cases, fit=("friction",), start=start, bounds={"friction": (3.0, 4.0)})
    assert fit.values[0] == pytest.approx(4.0, abs=1e-3)
    assert any(w.startswith("at a physical bound") and "friction" in w for w in fit.warnings)
