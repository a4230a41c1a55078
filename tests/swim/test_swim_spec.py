"""Every swim variant builds the same ODE as the ``build_swim`` of commit fa957ab.

``tests/data/golden/swim_rhs.npz`` (written by ``swim_rhs_make.py`` beside it, at fa957ab)
holds, for each variant of :data:`VARIANTS` (model, joint drive, water, runtime coefficients,
heading controller, lean path, servo envelope), every Function of the built system at random
inputs: ``rhs``, ``output``, ``initial``, ``probe``, ``power`` and, where the variant has them,
the servo loop's terms and the cached time terms. The systems built now must give the same
values to 1e-12 (relative to each array's largest entry) and the same layout.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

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


@pytest.mark.parametrize("variant", VARIANTS, ids=MAKE.tag)
def test_the_built_swim_is_the_recorded_one(variant, reference, models):
    key = MAKE.tag(variant)
    system = MAKE.build(variant, models)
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
            want = ref[name][i]
            scale = max(1.0, float(np.abs(want).max()))
            np.testing.assert_allclose(got[name], want, rtol=0, atol=1e-12 * scale, err_msg=f"{key}: {name}")
