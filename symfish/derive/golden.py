"""Golden numbers: D, h, c and inverse dynamics of a model at fixed states.

Regression data is stored as *numbers*, not symbolic expressions (those change
with the SymPy/SymEngine version while the physics does not). A golden file is
JSON (format 1)::

    {"format": 1, "model": "paper_fish", "sha256": "<model file hash>",
     "base": "planar", "coordinates": ["x", ...], "water": true,
     "tolerance": {"rtol": 1e-12, "atol": 1e-14}, "regenerate": "<command>",
     "states": [{"q": [...], "dq": [...], "ddq": [...]}, ...],
     "numbers": {"D": [nq×nq per state], "h": [...], "c": [...], "tau": [...]}}

SI units throughout: ``q`` in m and rad, ``dq`` in m/s and rad/s, ``ddq`` in
m/s² and rad/s²; D in kg / kg·m / kg·m², h, c, tau in N / N·m.
``tau = D ddq + h + c``. :func:`compare_golden` checks a derivation
(symbolic or compiled) entry by entry with ``|got − expected| ≤ atol + rtol
|expected|`` and names the first entry that differs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import symengine as se

from symfish.derive.dynamics import SymbolicDynamics, derive_dynamics
from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import DerivationError
from symfish.model.fish import FishModel

__all__ = [
    "GOLDEN_FORMAT",
    "QUANTITIES",
    "DEFAULT_RTOL",
    "DEFAULT_ATOL",
    "GoldenMismatch",
    "GoldenReport",
    "golden_states",
    "golden_numbers",
    "golden_document",
    "write_golden",
    "load_golden",
    "compare_golden",
]

GOLDEN_FORMAT = 1
QUANTITIES = ("D", "h", "c", "tau")
DEFAULT_RTOL = 1e-12
DEFAULT_ATOL = 1e-14

State = Mapping[str, Sequence[float]]


def golden_states(n_q: int, count: int = 5) -> list[dict[str, list[float]]]:
    """``count`` fixed, reproducible states ``{q, dq, ddq}`` for ``n_q`` coordinates.

    Closed-form (sines of incommensurate arguments), so they do not depend on a
    random generator's version. State 0 is the rest pose with only ``ddq``
    nonzero; the others have every coordinate, speed and acceleration nonzero,
    angles within ±0.9 rad (the joints' usual range).
    """
    states = []
    for s in range(count):
        rest = 0.0 if s == 0 else 1.0
        q = [rest * round(0.9 * math.sin(1.7 * s + 0.61 * k + 0.3), 12) for k in range(n_q)]
        dq = [rest * round(1.5 * math.sin(2.3 * s - 0.87 * k + 1.1), 12) for k in range(n_q)]
        ddq = [round(2.0 * math.cos(0.9 * s + 1.31 * k), 12) for k in range(n_q)]
        states.append({"q": q, "dq": dq, "ddq": ddq})
    return states


def _symbolic_evaluator(dyn: SymbolicDynamics):
    nq = dyn.n_q
    params = list(dyn.params.values)
    values = [dyn.params.values[p] for p in params]
    exprs = list(dyn.D) + list(dyn.h) + list(dyn.c)
    f = se.Lambdify(list(dyn.kin.q) + list(dyn.kin.dq) + params, exprs, cse=True)

    def evaluate(q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = np.asarray(f(np.concatenate([q, dq, values])), dtype=float).ravel()
        return out[: nq * nq].reshape(nq, nq), out[nq * nq : nq * nq + nq], out[nq * nq + nq :]

    return evaluate


def _compiled_evaluator(dyn: Any):
    fn = dyn.functions

    def evaluate(q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D = np.array(fn["mass_matrix"](q), dtype=float)
        h = np.array(fn["coriolis_matrix"](q, dq), dtype=float) @ dq
        return D, h, np.array(fn["gravity"](q), dtype=float).ravel()

    return evaluate


def golden_numbers(dyn: SymbolicDynamics | Any, states: Sequence[State]) -> dict[str, list]:
    """D, h, c and tau at each state, as nested lists of floats.

    ``dyn`` is a :class:`SymbolicDynamics` (evaluated with SymEngine) or the
    compiled ``Dynamics`` of :mod:`symfish.compile` (its CasADi functions);
    for the compiled form ``tau`` is its ``inverse_dynamics`` (the independent
    AD route), for the symbolic form ``D ddq + h + c``.
    """
    compiled = hasattr(dyn, "functions")
    evaluate = _compiled_evaluator(dyn) if compiled else _symbolic_evaluator(dyn)
    out: dict[str, list] = {k: [] for k in QUANTITIES}
    for i, state in enumerate(states):
        q, dq, ddq = (_vector(state, key, i, dyn.n_q) for key in ("q", "dq", "ddq"))
        D, h, c = evaluate(q, dq)
        if compiled:
            tau = np.array(dyn.functions["inverse_dynamics"](q, dq, ddq), dtype=float).ravel()
        else:
            tau = D @ ddq + h + c
        for key, value in zip(QUANTITIES, (D, h, c, tau), strict=True):
            out[key].append(value.tolist())
    return out


def _vector(state: State, key: str, index: int, n_q: int) -> np.ndarray:
    value = state.get(key) if isinstance(state, Mapping) else None
    try:
        vec = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if value is None or vec.shape != (n_q,) or not np.all(np.isfinite(vec)):
        raise DerivationError(f"golden state {index}: {key!r} must be {n_q} finite numbers, got {value!r}")
    return vec


def _regenerate_command(model: FishModel, path: Path) -> str:
    bundled = (
        model.path is not None
        and Path(model.path).parent.name == "models"
        and Path(model.path).parent.parent.name == "symfish"
    )
    source = model.name if bundled or not model.path else model.path
    return (
        'python -c "from symfish.model import load_model; from symfish.derive.golden import '
        f"write_golden; write_golden(load_model('{source}'), '{path}')\""
    )


def golden_document(
    model: FishModel, states: Sequence[State] | None = None, path: Path | str = "golden.json"
) -> dict[str, Any]:
    """The golden JSON document of ``model`` (water on) at ``states`` (default: golden_states)."""
    dyn = derive_dynamics(model, water=True)
    states = [dict(s) for s in (states if states is not None else golden_states(dyn.n_q))]
    return {
        "format": GOLDEN_FORMAT,
        "model": model.name,
        "sha256": model.sha256,
        "base": model.base,
        "coordinates": list(dyn.kin.names),
        "water": True,
        "tolerance": {"rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL},
        "note": "Numbers of D, h = C(q, dq) dq, c and tau = D ddq + h + c (SI units) "
        "from symfish.derive.derive_dynamics(model, water=True). Regenerate only "
        "after a deliberate change of the model or the physics, with the command below.",
        "regenerate": _regenerate_command(model, Path(path)),
        "states": states,
        "numbers": golden_numbers(dyn, states),
    }


def write_golden(model: FishModel, path: Path | str, states: Sequence[State] | None = None) -> dict[str, Any]:
    """Derive ``model`` and write its golden numbers as JSON to ``path``; return the document."""
    path = Path(path)
    doc = golden_document(model, states, path)
    atomic_write_text(path, json.dumps(doc, indent=1) + "\n")
    return doc


def load_golden(path: Path | str) -> dict[str, Any]:
    """Read a golden JSON file; :class:`DerivationError` naming the file if it is unusable."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise DerivationError(f"cannot read golden file {str(path)!r}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DerivationError(f"{path}: not a valid golden JSON file: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != GOLDEN_FORMAT:
        raise DerivationError(f"{path}: not a golden file of format {GOLDEN_FORMAT}")
    return doc


@dataclass(frozen=True)
class GoldenMismatch:
    """One entry that differs: ``function[state][entry]`` expected vs got."""

    function: str
    state: int
    entry: tuple[int, ...]
    expected: float
    got: float
    tolerance: float

    def __str__(self) -> str:
        where = f"{self.function}[{', '.join(map(str, self.entry))}]"
        return (
            f"{where} at state {self.state}: expected {self.expected!r}, got {self.got!r} "
            f"(|difference| {abs(self.got - self.expected):.3g} "
            f"> tolerance {self.tolerance:.3g})"
        )


@dataclass(frozen=True)
class GoldenReport:
    """Result of :func:`compare_golden`; ``ok`` when every entry is within tolerance."""

    model: str
    n_compared: int
    n_differing: int
    max_abs_error: float
    first: GoldenMismatch | None = None
    problems: list[str] = field(default_factory=list)
    sha256_matches: bool | None = None

    @property
    def ok(self) -> bool:
        """True when nothing differs and the golden data was complete."""
        return self.first is None and not self.problems

    def __str__(self) -> str:
        head = f"golden check of {self.model}: {self.n_compared} numbers compared"
        if self.ok:
            return f"{head}, all agree (max |difference| {self.max_abs_error:.3g})"
        lines = [f"{head}, {self.n_differing} differ"]
        if self.first is not None:
            lines.append(f"  first difference: {self.first}")
        lines += [f"  {p}" for p in self.problems]
        if self.sha256_matches is False:
            lines.append("  note: the model file changed since the golden numbers were written")
        return "\n".join(lines)


def compare_golden(
    dyn: SymbolicDynamics | Any,
    golden: Mapping[str, Any],
    rtol: float | None = None,
    atol: float | None = None,
    model: FishModel | None = None,
) -> GoldenReport:
    """Compare a fresh derivation with golden numbers; report the first differing entry.

    Tolerances default to the golden file's own (``tolerance`` table), else
    :data:`DEFAULT_RTOL` / :data:`DEFAULT_ATOL`. Entries are visited in the
    order quantity (D, h, c, tau), state, row-major entry. ``model`` (optional)
    only adds whether its sha256 matches the one recorded. Missing quantities
    or wrong shapes are listed in ``problems``; a malformed state raises
    :class:`DerivationError`. Typical use (``symfish derive --check``)::

        report = compare_golden(derive_dynamics(model), load_golden(path), model=model)
        if not report.ok:
            print(report)  # names the first differing entry
    """
    tol = golden.get("tolerance") if isinstance(golden.get("tolerance"), Mapping) else {}
    rtol = float(tol.get("rtol", DEFAULT_RTOL)) if rtol is None else rtol
    atol = float(tol.get("atol", DEFAULT_ATOL)) if atol is None else atol
    name = str(golden.get("model", getattr(dyn, "model_name", "?")))
    sha = None if model is None or "sha256" not in golden else model.sha256 == golden["sha256"]
    states, numbers = golden.get("states"), golden.get("numbers")
    if not isinstance(states, list) or not isinstance(numbers, Mapping):
        problem = "golden data has no 'states' list or 'numbers' table"
        return GoldenReport(name, 0, 0, 0.0, None, [problem], sha)
    fresh = golden_numbers(dyn, states)
    problems, first, n_compared, n_diff, worst = [], None, 0, 0, 0.0
    for key in QUANTITIES:
        if key not in numbers:
            problems.append(f"golden data has no numbers for {key!r}")
            continue
        try:
            expected = np.asarray(numbers[key], dtype=float)
        except (TypeError, ValueError):
            problems.append(f"{key}: golden numbers are not a numeric array")
            continue
        got = np.asarray(fresh[key], dtype=float)
        if expected.shape != got.shape:
            problems.append(f"{key}: golden shape {expected.shape}, derived shape {got.shape}")
            continue
        err = np.abs(got - expected)
        bad = ~(err <= atol + rtol * np.abs(expected))  # NaN counts as bad
        n_compared += err.size
        n_diff += int(bad.sum())
        worst = max(worst, float(np.nanmax(err)) if err.size else 0.0)
        if first is None and bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            first = GoldenMismatch(
                key, idx[0], idx[1:], float(expected[idx]), float(got[idx]), atol + rtol * abs(float(expected[idx]))
            )
    return GoldenReport(name, n_compared, n_diff, worst, first, problems, sha)
