"""symfish against an independent sympy.physics.mechanics derivation (water off).

A planar-base chain with 2 joints and general DH rows (θ0, d, α ≠ 0, full
inertia tensors) is modelled with ``ReferenceFrame``/``Point``/``RigidBody``
and ``KanesMethod`` (generalised speeds u = q̇, so Kane's equations are the
Lagrange equations); its mass matrix and forcing (``M q̈ = f``, so
``f = −(h + c)``) are compared with symfish's at random states.
Tolerance: relative ``max|ours − ref| / max|ref|`` ≤ 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from sympy.physics import mechanics as me

from symfish.model import FishModel
from tests.helpers.derive import chain_model, compiled, evaluate

RTOL = 1e-9


def _link_symbols(i: int) -> tuple:
    """Symbolic mass, COM (3) and inertia (6) of link i."""
    return sp.symbols(f"m{i} cx{i} cy{i} cz{i} Ixx{i} Iyy{i} Izz{i} Ixy{i} Ixz{i} Iyz{i}")


def _rigid_body(
    i: int, N: me.ReferenceFrame, frame: me.ReferenceFrame, origin: me.Point, symbols: tuple
) -> me.RigidBody:
    """Link i fixed in ``frame`` at ``origin``, its COM velocity set in the world frame N."""
    m, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz = symbols
    com = origin.locatenew(f"G{i}", cx * frame.x + cy * frame.y + cz * frame.z)
    com.v2pt_theory(origin, N, frame)
    dyadic = me.inertia(frame, ixx, iyy, izz, ixy, iyz, ixz)
    return me.RigidBody(f"B{i}", com, frame, m, (dyadic, com))


def _parameter_values(model: FishModel) -> list[float]:
    values = [model.water.gravity_m_s2]
    for link in model.links:
        values += [link.mass_kg, *link.com_m, *link.inertia_kg_m2]
    for joint in model.joints:
        values += [joint.theta_offset_rad, joint.d_m, joint.a_m, joint.alpha_rad]
    return values


def mechanics_model(model: FishModel):
    """``(q, dq) → (M, f)`` of the chain by KanesMethod (u = q̇, so ``M q̈ = f``).

    Parameters stay symbolic during the derivation (much faster in SymPy than
    floats) and are passed to the lambdified functions.
    """
    assert model.base == "planar"
    n, nq = model.n_joints, 3 + model.n_joints
    q, u = me.dynamicsymbols(f"q0:{nq}"), me.dynamicsymbols(f"u0:{nq}")
    g = sp.Symbol("g")
    links = [_link_symbols(i) for i in range(n + 1)]
    rows = [sp.symbols(f"th{i} d{i} a{i} al{i}") for i in range(1, n + 1)]
    N = me.ReferenceFrame("N")
    world = me.Point("O")
    world.set_vel(N, 0)
    frame = N.orientnew("A0", "Axis", (q[2], N.z))
    origin = world.locatenew("P0", q[0] * N.x + q[1] * N.y)
    origin.set_vel(N, u[0] * N.x + u[1] * N.y)
    frame.set_ang_vel(N, u[2] * N.z)
    bodies = [_rigid_body(0, N, frame, origin, links[0])]
    for i, (theta0, d, a, alpha) in enumerate(rows):
        turned = frame.orientnew(f"R{i + 1}", "Axis", (theta0 + q[3 + i], frame.z))
        turned.set_ang_vel(frame, u[3 + i] * frame.z)
        parent = origin
        origin = parent.locatenew(f"P{i + 1}", d * frame.z + a * turned.x)
        origin.v2pt_theory(parent, N, turned)
        frame = turned.orientnew(f"A{i + 1}", "Axis", (alpha, turned.x))
        bodies.append(_rigid_body(i + 1, N, frame, origin, links[i + 1]))
    loads = [(b.masscenter, -b.mass * g * N.z) for b in bodies]
    kd_eqs = [qi.diff() - ui for qi, ui in zip(q, u, strict=True)]
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd_eqs)
    kane.kanes_equations(bodies, loads)
    params = [g] + [s for link in links for s in link] + [s for row in rows for s in row]
    values = _parameter_values(model)
    M_fn = sp.lambdify([q, u, params], kane.mass_matrix, "numpy", cse=True)
    f_fn = sp.lambdify([q, u, params], kane.forcing, "numpy", cse=True)
    return (lambda qv, dqv: M_fn(qv, dqv, values)), (lambda qv, dqv: f_fn(qv, dqv, values))


@pytest.fixture(scope="module")
def chain() -> FishModel:
    return chain_model(2, "planar", seed=42)


@pytest.fixture(scope="module")
def reference(chain: FishModel):
    return mechanics_model(chain)


def _relative(ours: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(ours - ref)) / np.max(np.abs(ref)))


def test_mass_matrix_and_forcing_match_sympy_mechanics(chain: FishModel, reference) -> None:
    M_fn, f_fn = reference
    dyn = compiled(chain, water=False)
    rng = np.random.default_rng(3)
    worst_M = worst_f = 0.0
    for _ in range(30):
        q = rng.uniform(-np.pi, np.pi, dyn.n_q)
        dq = rng.normal(size=dyn.n_q)
        M_ref = np.array(M_fn(q, dq), dtype=float)
        f_ref = np.array(f_fn(q, dq), dtype=float).ravel()
        worst_M = max(worst_M, _relative(evaluate(dyn.mass_matrix, q), M_ref))
        worst_f = max(worst_f, _relative(-evaluate(dyn.bias, q, dq).ravel(), f_ref))
    print(f"sympy.mechanics: D {worst_M:.3g}, forcing {worst_f:.3g}")
    assert worst_M <= RTOL
    assert worst_f <= RTOL


def test_gravity_is_part_of_the_forcing(chain: FishModel, reference) -> None:
    """At rest the forcing is −c alone, and it is nonzero for this tilted chain."""
    _, f_fn = reference
    dyn = compiled(chain, water=False)
    q = np.array([0.1, -0.2, 0.3, 0.4, -0.5])
    f_ref = np.array(f_fn(q, np.zeros(5)), dtype=float).ravel()
    c = evaluate(dyn.gravity, q).ravel()
    assert np.max(np.abs(f_ref)) > 0.01  # N·m
    assert _relative(-c, f_ref) <= RTOL
