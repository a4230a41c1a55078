"""Helpers for the derivation tests: random chains and cached derivations.

``chain_model(n, base, seed, ...)`` builds a valid n-joint :class:`FishModel`
through :func:`symfish.model.parse_model` with random but physically valid
masses, COMs, inertias (positive definite, triangle inequality) and DH rows.
Derivations and compilations are cached for the whole session, keyed by the
model (a frozen, hashable dataclass) and the water flag.
"""

from __future__ import annotations

import functools
import json

import numpy as np

from symfish.compile.functions import Dynamics, compile_dynamics
from symfish.derive import SymbolicDynamics, derive_dynamics
from symfish.model import FishModel, parse_model
from tests.helpers.fishgen import CALIBRATION, SERVO


def random_inertia(rng: np.random.Generator) -> list[float]:
    """A random rotational inertia about the COM (kg·m²), as [Ixx Iyy Izz Ixy Ixz Iyz].

    Principal moments come from random second moments of mass (sx, sy, sz),
    ``(sy + sz, sx + sz, sx + sy)``, so they are those of a real body (triangle
    inequality); a random rotation makes the products of inertia nonzero.
    """
    sx, sy, sz = rng.uniform(2e-5, 5e-4, size=3)
    a, b, c = sy + sz, sx + sz, sx + sy
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    inertia = Q @ np.diag([a, b, c]) @ Q.T
    return [
        float(inertia[0, 0]),
        float(inertia[1, 1]),
        float(inertia[2, 2]),
        float(inertia[0, 1]),
        float(inertia[0, 2]),
        float(inertia[1, 2]),
    ]


def chain_table(n: int, base: str = "planar", seed: int = 0, spatial_dh: bool = True, widths: bool = False) -> dict:
    """The parsed-TOML table of a random n-joint chain.

    ``spatial_dh``: draw nonzero ``d`` and ``alpha`` and ``theta_offset`` (a
    general 3-D chain); otherwise only ``a`` (a horizontal planar fish whose
    joints all stay vertical). ``widths``: draw each link's ``width_m`` too (a
    non-round section, whose added mass and inertia differ along y and z).
    """
    rng = np.random.default_rng(seed)
    links = []
    for i in range(n + 1):
        links.append(
            {
                "name": f"link{i}",
                "mass_kg": float(rng.uniform(0.05, 0.5)),
                "com_m": [float(v) for v in rng.uniform(-0.08, 0.08, size=3)],
                "inertia_kg_m2": random_inertia(rng),
                "length_m": float(rng.uniform(0.05, 0.2)),
                "centre_m": [float(v) for v in rng.uniform(-0.08, 0.08, size=3)],
                "span_m": float(rng.uniform(0.02, 0.1)),
                "volume_m3": float(rng.uniform(0.5e-4, 4e-4)),
            }
        )
        if widths:
            links[-1]["width_m"] = float(rng.uniform(0.01, 0.1))
    joints = []
    for i in range(n):
        joints.append(
            {
                "name": f"joint{i + 1}",
                "servo": "S",
                "theta_offset_rad": float(rng.uniform(-1.0, 1.0)) if spatial_dh else 0.0,
                "d_m": float(rng.uniform(-0.05, 0.05)) if spatial_dh else 0.0,
                "a_m": float(-rng.uniform(0.05, 0.2)),
                "alpha_rad": float(rng.uniform(-1.5, 1.5)) if spatial_dh else 0.0,
                "angle_min_rad": -0.9,
                "angle_max_rad": 0.9,
                "calibration": dict(CALIBRATION),
            }
        )
    return {
        "model": {"name": f"chain{n}_{base}_{seed}", "base": base},
        "water": {
            "density_kg_m3": 1000.0,
            "gravity_m_s2": 9.81,
            "added_mass_coefficient": 1.0,
            "drag_coefficient": 1.5,
            "friction_coefficient": 0.02,
        },
        "servos": {"S": dict(SERVO)},
        "links": links,
        "joints": joints,
    }


def chain_model(n: int, base: str = "planar", seed: int = 0, spatial_dh: bool = True) -> FishModel:
    """A random valid n-joint chain model (see :func:`chain_table`)."""
    return parse_model(chain_table(n, base, seed, spatial_dh))


@functools.cache
def derived(model: FishModel, water: bool = True) -> SymbolicDynamics:
    """Session-cached symbolic derivation."""
    return derive_dynamics(model, water=water)


@functools.cache
def compiled(model: FishModel, water: bool = True) -> Dynamics:
    """Session-cached compiled dynamics."""
    return compile_dynamics(derived(model, water))


def evaluate(f, *args) -> np.ndarray:
    """Call a casadi Function on numpy arrays, returning its first output as an ndarray."""
    out = f(*args)
    return np.array(out[0] if isinstance(out, tuple) else out, dtype=float)


@functools.cache
def symbolic_evaluator(model: FishModel, water: bool = True):
    """``(q, dq) → (D, h, c)`` evaluated from the symbolic derivation (SymEngine, no CasADi)."""
    import symengine as se

    dyn = derived(model, water)
    nq = dyn.n_q
    f = se.Lambdify(list(dyn.kin.q) + list(dyn.kin.dq), list(dyn.D) + list(dyn.h) + list(dyn.c), cse=True)

    def evaluate(q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = np.asarray(f(np.concatenate([q, dq])), dtype=float).ravel()
        return out[: nq * nq].reshape(nq, nq), out[nq * nq : nq * nq + nq], out[nq * nq + nq :]

    return evaluate


def to_toml(table: dict) -> str:
    """Serialise a model table (as :func:`chain_table` or tomllib give it) back to TOML text.

    Enough for model files: scalar keys first, then sub-tables, then arrays of
    tables (with their own sub-tables). Floats use ``repr`` (``nan``/``inf``
    are valid TOML).
    """
    lines: list[str] = []
    _toml_table(lines, table, "")
    return "\n".join(lines) + "\n"


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, float):
        return repr(value) if np.isfinite(value) else ("nan" if np.isnan(value) else ("inf" if value > 0 else "-inf"))
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return str(value)


def _toml_table(lines: list[str], table: dict, prefix: str) -> None:
    def key(k: str) -> str:
        return f"{prefix}.{json.dumps(k)}" if prefix else json.dumps(k)

    for k, v in table.items():
        is_array_of_tables = isinstance(v, list) and v and all(isinstance(e, dict) for e in v)
        if not isinstance(v, dict) and not is_array_of_tables:
            lines.append(f"{json.dumps(k)} = {_toml_value(v)}")
    for k, v in table.items():
        if isinstance(v, dict):
            lines.append(f"\n[{key(k)}]")
            _toml_table(lines, v, key(k))
    for k, v in table.items():
        if isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            for entry in v:
                lines.append(f"\n[[{key(k)}]]")
                _toml_table(lines, entry, key(k))
