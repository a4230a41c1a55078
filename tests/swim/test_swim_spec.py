"""A swim is described by a SwimSpec, refused whole when it has no meaning, and composed into
the same ODE as the ``build_swim`` of commit fa957ab.

``tests/data/golden/swim_rhs.npz`` (written by ``swim_rhs_make.py`` beside it, at fa957ab;
``paper_fish_3d``'s variants recorded again at the same inputs when its neutral links' net weight
became exactly 0: the maker's docstring)
holds, for each variant of :data:`VARIANTS` (model, joint drive, water, runtime coefficients,
heading controller, lean path, servo envelope), every Function of the built system at random
inputs: ``rhs``, ``output``, ``initial``, ``probe``, ``power`` and, where the variant has them,
the servo loop's terms and the cached time terms. The systems built now must give the same
values to 1e-12 (relative to each array's largest entry) and the same layout. ``build_swim``,
the keyword form, stays the same build. One meaning has changed since the recording: a 6-DOF
prescribed swim's cached time terms hold ``D(q₀)``'s LDLᵀ diagonal as its reciprocals ``1/d``
(so the step's solve multiplies), which :func:`recorded_as_now` applies to the recorded ``d``.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from symfish.infra.errors import SimulationError
from symfish.swim.compose import compose_swim
from symfish.swim.control import HeadingController
from symfish.swim.servo import ServoModel
from symfish.swim.spec import SwimSpec
from symfish.swim.system import build_swim

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden"


def _maker():
    spec = importlib.util.spec_from_file_location("swim_rhs_make", GOLDEN / "swim_rhs_make.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MAKE = _maker()
VARIANTS = MAKE.VARIANTS


@pytest.fixture(scope="module")
def reference():
    with np.load(GOLDEN / "swim_rhs.npz") as data:
        return dict(data)


@pytest.fixture(scope="module")
def models():
    return MAKE.models()


def spec_of(variant: tuple, models: dict) -> SwimSpec:
    """The variant as a SwimSpec (``MAKE.build`` is its keyword form)."""
    name, mode, own, coef, ctrl, lean, envelope = variant
    model, dyn = models[name]
    return SwimSpec(
        model,
        dyn,
        MAKE.sine_motion(model.n_joints),
        mode=mode,
        hydro=None if own else MAKE.given_water(model, dyn, coef),
        servo=MAKE.servo(model, envelope) if mode == "torque" else None,
        controller=HeadingController() if ctrl else None,
        coefficients=coef,
        lean=lean,
    )


def recorded_as_now(variant: tuple, name: str, value: np.ndarray, models: dict) -> np.ndarray:
    """A recorded output in today's meaning: a 6-DOF prescribed swim's ``time_terms`` (the joints'
    q, q̇, q̈, then L by rows, the diagonal, ``D_jb``: :meth:`LevelFrameEquations.joint_terms_of`)
    with the diagonal's six entries as their reciprocals; every other output as recorded."""
    model = models[variant[0]][0]
    if name != "time_terms" or model.base != "6dof" or variant[1] != "prescribed":
        return value
    first = 3 * model.n_joints + 15  # after the wave and L's 15 entries below the diagonal
    now = np.array(value, dtype=float)
    now[first : first + 6] = 1 / now[first : first + 6]
    return now


@pytest.mark.parametrize("variant", VARIANTS, ids=MAKE.tag)
def test_the_built_swim_is_the_recorded_one(variant, reference, models):
    key = MAKE.tag(variant)
    system = compose_swim(spec_of(variant, models))
    ref = {k[len(key) + 1 :]: v for k, v in reference.items() if k.startswith(key + "/")}
    now = MAKE.layout(system)
    assert str(now["names"]) == str(ref["names"])
    np.testing.assert_array_equal(now["sizes"], ref["sizes"])
    np.testing.assert_array_equal(now["slices"], ref["slices"])
    outputs = [k for k in ref if "/" not in k and k not in now]
    assert {"rhs", "output", "initial", "probe", "power"} <= set(outputs)
    for i in range(MAKE.SAMPLES):
        arg = {k[3:]: v[i] for k, v in ref.items() if k.startswith("in/")}
        got = MAKE.evaluate(system, arg)
        assert sorted(got) == sorted(outputs)
        for name in outputs:
            want = recorded_as_now(variant, name, ref[name][i], models)
            scale = max(1.0, float(np.abs(ref[name][i]).max()))  # the recording's own scale
            np.testing.assert_allclose(got[name], want, rtol=0, atol=1e-12 * scale, err_msg=f"{key}: {name}")


@pytest.mark.parametrize("variant", [v for v in VARIANTS if not v[5] and v[3] == v[4]], ids=MAKE.tag)
def test_the_keyword_form_is_the_same_build(variant, models):
    old, new = MAKE.build(variant, models), compose_swim(spec_of(variant, models))
    assert sorted(old.functions) == sorted(new.functions)
    for k, f in new.functions.items():
        assert old.functions[k].serialize() == f.serialize(), k
    assert (old.output_slices, old.n_wave_params, old.coefficient_names) == (
        new.output_slices,
        new.n_wave_params,
        new.coefficient_names,
    )


def _refused(field: str, **fields) -> None:
    with pytest.raises(SimulationError) as info:
        SwimSpec(**fields)
    assert [p.field for p in info.value.problems] == [field], info.value
    assert field in str(info.value)


@pytest.fixture(scope="module")
def planar(models):
    model, dyn = models["paper_fish"]
    return {"model": model, "dynamics": dyn, "motion": MAKE.sine_motion(model.n_joints)}


@pytest.fixture(scope="module")
def spatial(models):
    model, dyn = models["paper_fish_3d"]
    return {"model": model, "dynamics": dyn, "motion": MAKE.sine_motion(model.n_joints)}


def test_a_valid_spec_is_made_and_knows_its_base(planar, spatial):
    assert SwimSpec(**planar, lean=True).base == "planar"
    assert SwimSpec(**spatial, mode="torque", servo=ServoModel.from_model(spatial["model"])).base == "6dof"
    assert SwimSpec(**planar, mode="torque").servos == ServoModel.from_model(planar["model"])


def test_an_unknown_mode_is_refused(planar):
    _refused("mode", **planar, mode="sideways")


def test_servo_data_for_prescribed_joints_is_refused(planar):
    _refused("servo", **planar, servo=ServoModel.from_model(planar["model"]))


def test_the_lean_path_is_refused_for_driven_joints_and_a_6dof_base(planar, spatial):
    _refused("lean", **planar, mode="torque", lean=True)
    _refused("lean", **spatial, lean=True)


def test_servos_must_match_the_joints_and_name_an_envelope(planar):
    own = ServoModel.from_model(planar["model"])
    short = dataclasses.replace(own, stall_torque_N_m=own.stall_torque_N_m[:1])  # one servo, two joints
    _refused("servo.stall_torque_N_m", **planar, mode="torque", servo=short)
    _refused("servo.envelope", **planar, mode="torque", servo=dataclasses.replace(own, envelope="soft"))


def test_a_motion_of_the_wrong_shape_is_refused(planar, spatial):
    _refused("motion", **{**planar, "motion": spatial["motion"]})  # four joints for a two-joint fish


def test_water_of_the_wrong_signature_is_refused(planar, models):
    model, dyn = models["paper_fish"]
    _refused("hydro", **planar, hydro=MAKE.given_water(model, dyn, False), coefficients=True)
    _refused("hydro", **planar, hydro=MAKE.given_water(model, dyn, True))


def test_dynamics_of_another_model_are_refused(planar, spatial):
    _refused("dynamics", **{**planar, "dynamics": spatial["dynamics"]})


def test_a_3d_target_for_a_planar_fish_is_refused(planar):
    _refused("controller.target_m", **planar, controller=HeadingController(target_m=(1.0, 0.0, -0.2)))


def test_metadata_out_of_range_is_refused(planar):
    _refused("ramp_s", **planar, ramp_s=-0.5)
    _refused("frequency_index", **planar, frequency_index=3)  # the sine motion has 3 parameters


def test_a_field_of_the_wrong_type_is_refused_first(planar):
    _refused("model", **{**planar, "model": "paper_fish"})
    _refused("motion", **{**planar, "motion": ca.SX.sym("t")})


def test_the_keyword_form_refuses_the_same(planar):
    with pytest.raises(SimulationError, match="lean"):
        build_swim(planar["model"], planar["dynamics"], planar["motion"], mode="torque", lean=True)
