"""Families that are one wave at equal tail amplitude (why the p2p table repeats rows), and
that they are not aliases: other coefficients give other waves."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from symfish.model import load_model
from symfish.studies.p2p_notes import identical_swims, notes
from symfish.swim.fish import SwimWave, wave_params
from symfish.waves import get_family, make_wave

MODEL = load_model("paper_fish")
L = MODEL.body_length_m
X, T = (a.ravel() for a in np.meshgrid(np.linspace(0.0, L, 61), np.linspace(0.0, 2 / 1.1, 41)))
PAIRS = [
    ("lh-quadratic", "nurb-norm-quadratic", {}),
    ("lh-cubic", "nurb-norm-cubic", {"c3": 0.01}),  # the same coefficients on both sides
    ("nurbs-quadratic", "nurbs-cubic", {}),
]


def scaled_h(family: str, params: dict | None = None, amplitude: float | None = 0.1) -> np.ndarray:
    """h(x, t) (m) of the p2p study's wave for ``family``: gain × the family's wave."""
    p = wave_params(MODEL, SwimWave(family, 1.1, 0.95, amplitude, params or {}))
    values = dict(zip(get_family(family).param_names, p[:-1], strict=True))
    return p[-1] * np.asarray(make_wave(family, L=L, **values).h(X, T)).ravel()


@pytest.mark.parametrize(("one", "other", "params"), PAIRS)
def test_pairs_are_one_wave_at_equal_tail_amplitude(one, other, params):
    a, b = scaled_h(one, params), scaled_h(other, params)
    assert np.abs(a).max() == pytest.approx(0.1 * L, rel=1e-3)
    assert np.abs(a - b).max() < 1e-12 * L


def test_normalised_envelope_is_the_lighthill_one_over_its_norm():
    c = {"c1": 0.002, "c2": 0.00835}
    plain, norm = scaled_h("lh-quadratic", c, None), scaled_h("nurb-norm-quadratic", c, None)
    assert np.allclose(norm * math.hypot(*c.values()), plain, rtol=0, atol=1e-15)
    assert np.abs(norm - plain).max() > 0.1  # unscaled they differ by a factor ~116


@pytest.mark.parametrize(("pair", "change"), [(2, {"P2": 0.02}), (0, {"c2": 0.02}), (1, {"c3": 0.3})])
def test_other_coefficients_give_another_wave(pair, change):
    """Not an alias in the registry or a cache: one changed coefficient separates the pair."""
    one, other, params = PAIRS[pair]
    assert np.abs(scaled_h(one, params) - scaled_h(other, {**params, **change})).max() > 1e-3 * L


def test_identical_swims_are_found_from_the_samples_alone():
    q = np.linspace(0.0, 1.0, 30).reshape(10, 3)
    swims = {
        "a": SimpleNamespace(q=q),
        "b": SimpleNamespace(q=q + 1e-12),
        "c": SimpleNamespace(q=q + 1e-6),
        "nurbs-quadratic": SimpleNamespace(q=2 * q),
        "nurbs-cubic": SimpleNamespace(q=2 * q),
    }
    assert identical_swims(swims) == [("a", "b"), ("nurbs-quadratic", "nurbs-cubic")]
    text = notes(swims)
    assert text[0] == "note: b swam exactly as a: their waves coincide at equal tail amplitude"
    assert "Videler-Hess" in text[1] and text[1].startswith("note: nurbs-cubic swam exactly as nurbs-quadratic")
