"""The water as a list of terms: today's terms reproduce the loads of before, and a new term is one class.

* The generalised forces, the diagnostics and the link-frame wrenches of the
  four bundled models at random states equal those of the hydro.py before
  the terms protocol (commit 547c415; ``tests/data/golden/water_loads.npz``,
  written by ``water_loads_make.py`` beside it) exactly (``paper_fish_3d``'s written again when
  its neutral links' net weight became exactly 0: the maker's docstring).
* A term added in a test (a constant axial force at the nose) is one class
  and a catalogue entry: the world-frame ``Q`` is ``J_noseᵀ F``, and the
  link-frame wrenches agree with it, without touching the assembly.
* Coefficient records: names, keys, the model file's values, ranges that
  hold the bundled values; the ``[water] terms`` list is checked.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from symfish.compile.build import build_dynamics
from symfish.infra.errors import ModelError
from symfish.model import bundled_models, load_model, parse_model
from symfish.water import catalogue
from symfish.water.catalogue import CoefficientSpec
from symfish.water.hydro import HydroOptions, build_hydro, build_link_water
from symfish.water.records import coefficient_names, coefficient_records, default_coefficients, with_coefficients
from symfish.water.registry import OPTIONAL_TERMS
from symfish.water.terms import Coefs, LinkMotion, PointTerm

GOLDEN = Path(__file__).parent.parent / "data" / "golden"


def test_todays_terms_reproduce_the_loads_of_before_exactly(tmp_path) -> None:
    spec = importlib.util.spec_from_file_location("water_loads_make", GOLDEN / "water_loads_make.py")
    assert spec and spec.loader
    import sys

    argv, sys.argv = sys.argv, ["water_loads_make.py", str(tmp_path / "now.npz")]
    try:
        spec.loader.exec_module(importlib.util.module_from_spec(spec))
    finally:
        sys.argv = argv
    before, now = np.load(GOLDEN / "water_loads.npz"), np.load(tmp_path / "now.npz")
    assert sorted(before.files) == sorted(now.files) and len(before.files) == 108
    for key in before.files:
        np.testing.assert_array_equal(now[key], before[key], err_msg=key)


def test_records_name_the_model_files_values_within_their_ranges() -> None:
    for name in bundled_models():
        model = load_model(name)
        records = coefficient_records(model)
        extra = {"srl_tendon_fish": ("form_drag", "separation")}.get(name, ())  # its file names the selected set
        assert coefficient_names(model) == ("added_mass", "drag", "friction", "trailing_edge") + extra
        w = model.water
        assert [r.value for r in records[:4]] == [
            w.added_mass_coefficient,
            w.drag_coefficient,
            w.friction_coefficient,
            w.trailing_edge_scale,
        ]
        assert [r.key for r in records[:4]] == [
            "added_mass_coefficient",
            "drag_coefficient",
            "friction_coefficient",
            "trailing_edge_scale",
        ]
        for r in records:
            lo, hi = r.range
            assert lo <= r.value <= hi, (name, r.name)
            assert r.spec.source and r.spec.units
    lam = with_coefficients(load_model("paper_fish"), {"friction": 3.0})
    assert dict(zip(coefficient_names(lam), default_coefficients(lam), strict=True))["friction"] == 3.0


def _model_text(terms: str) -> str:
    text = (Path(load_model("paper_fish").path)).read_text()
    return text.replace("[water]\n", f"[water]\nterms = {terms}\n", 1)


def test_an_unknown_term_is_refused_naming_the_field() -> None:
    import tomllib

    with pytest.raises(ModelError) as err:
        parse_model(tomllib.loads(_model_text('["no_such_term"]')), "fish.toml")
    assert "water.terms" in str(err.value) and "no_such_term" in str(err.value)


class _NosePush(PointTerm):
    """A test term: a constant axial force ``push`` (N) at the nose of link 0, along its axis."""

    name, owns, group = "nose_push", ("push",), "nose_push"

    def applies(self, model, i: int) -> bool:
        return i == 0

    def point(self, model, k: LinkMotion, c: Coefs, eps: float):
        return k.link.length_m / 2.0, c["push"] * k.frame[0]


@pytest.fixture
def with_nose_push(monkeypatch):
    monkeypatch.setitem(
        catalogue.OPTIONAL,
        "nose_push",
        (CoefficientSpec("push", "nose_push_N", 0.3, 0.0, 1.0, "a test", "N", True, "nose_push"),),
    )
    monkeypatch.setitem(OPTIONAL_TERMS, "nose_push", _NosePush())
    import tomllib

    return parse_model(
        tomllib.loads(_model_text('["nose_push"]').replace("[water]\n", "[water]\nnose_push_N = 0.25\n", 1)),
        "fish.toml",
    )


def test_a_new_term_is_one_class_in_both_frames(with_nose_push) -> None:
    model = with_nose_push
    assert coefficient_names(model)[-1] == "push" and default_coefficients(model)[-1] == 0.25
    base = load_model("paper_fish")
    dyn = build_dynamics(model)
    rng = np.random.default_rng(3)
    q, dq = rng.normal(size=dyn.n_q) * 0.3, rng.normal(size=dyn.n_q) * 0.3
    with_push = np.asarray(build_hydro(model, dyn)(q, dq)).ravel()
    without = np.asarray(build_hydro(base, dyn)(q, dq)).ravel()
    qs = ca.SX.sym("q", dyn.n_q)
    _o, rot, _c, centre = dyn.link_poses(qs)
    nose = centre[:, 0] + model.links[0].length_m / 2 * rot[:, 0]
    J = ca.Function("J", [qs], [ca.jacobian(nose, qs), rot[:, 0]])
    Jn, tau = (np.asarray(v) for v in J(q))
    np.testing.assert_allclose(with_push - without, Jn.T @ (0.25 * tau.ravel()), rtol=0, atol=1e-12)
    # runtime coefficient: the push is the last entry of c
    c = default_coefficients(model)
    c[-1] = 0.5
    runtime = np.asarray(build_hydro(model, dyn, coefficients=True)(q, dq, c)).ravel()
    np.testing.assert_allclose(runtime - without, Jn.T @ (0.5 * tau.ravel()), rtol=0, atol=1e-12)
    # link frame: the nose wrench on link 0 is the push at (centre + ℓ/2) along x
    nu = rng.normal(size=(6, len(model.links)))
    dw = np.asarray(build_link_water(model)(nu)) - np.asarray(build_link_water(base)(nu))
    r = np.array(model.links[0].centre_m) + [model.links[0].length_m / 2, 0, 0]
    np.testing.assert_allclose(dw[:, 0], np.concatenate([np.cross(r, [0.25, 0, 0]), [0.25, 0, 0]]), atol=1e-15)
    assert np.all(dw[:, 1:] == 0)
    assert HydroOptions().drag  # the optional term has no switch: on whenever the model names it
