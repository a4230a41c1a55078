"""Generated C: deterministic, fresh for the bundled models, and the compiled library agrees."""

from pathlib import Path

import numpy as np
import pytest

from symfish.compile.batch import BatchedFunction
from symfish.compile.build import build_dynamics, codegen_files, jit_dynamics
from symfish.model import bundled_models, load_model

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", bundled_models())
def test_checked_in_c_code_is_fresh(name):
    """Regenerating the bundled model's C gives the checked-in bytes.

    Regenerate with ``symfish derive NAME --codegen``.
    """
    files = codegen_files(build_dynamics(load_model(name)))
    folder = ROOT / "codegen" / "generated" / name
    assert sorted(files) == sorted(p.name for p in folder.iterdir())
    for fname, text in files.items():
        assert (folder / fname).read_text() == text, f"{folder / fname} is stale"


def test_codegen_is_deterministic_across_fresh_derivations():
    model = load_model("paper_fish")
    from symfish.compile.functions import compile_dynamics
    from symfish.derive.dynamics import derive_dynamics

    first = codegen_files(compile_dynamics(derive_dynamics(model)))
    second = codegen_files(compile_dynamics(derive_dynamics(model)))
    assert first == second


def test_jit_library_matches_interpreted_and_is_reused():
    model = load_model("paper_fish")
    dyn = build_dynamics(model)
    jit, cached = jit_dynamics(model)
    again, cached_again = jit_dynamics(model)
    assert cached_again is True
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, dq, ddq = rng.normal(size=(3, dyn.n_q))
        for name in ("mass_matrix", "inverse_dynamics"):
            args = (q,) if name == "mass_matrix" else (q, dq, ddq)
            np.testing.assert_allclose(
                np.array(jit.functions[name](*args)), np.array(dyn.functions[name](*args)), rtol=1e-13, atol=1e-15
            )
            np.testing.assert_allclose(
                np.array(again.functions[name](*args)), np.array(dyn.functions[name](*args)), rtol=1e-13, atol=1e-15
            )


@pytest.mark.parametrize("threads", [1, 2])
def test_batched_inverse_dynamics_matches_single_calls(threads):
    dyn = build_dynamics(load_model("fish_4link"))
    batch = BatchedFunction(dyn.inverse_dynamics, threads=threads)
    rng = np.random.default_rng(2)
    n = 257
    q, dq, ddq = (rng.normal(size=(n, dyn.n_q)) for _ in range(3))
    (tau,) = batch(q, dq, ddq)
    expected = np.array(dyn.inverse_dynamics.map(n)(q.T, dq.T, ddq.T)).T
    np.testing.assert_allclose(tau, expected, rtol=1e-13, atol=1e-14)


def test_batched_wrong_shape_is_a_clear_error():
    from symfish.infra.errors import CompileError

    dyn = build_dynamics(load_model("paper_fish"))
    batch = BatchedFunction(dyn.mass_matrix, threads=1)
    with pytest.raises(CompileError, match="must have shape"):
        batch(np.zeros((4, dyn.n_q + 1)))
