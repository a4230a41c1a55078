"""Named CasADi functions of a derived fish: the compiled form of the dynamics.

Parameters (masses, lengths, water) are **baked in**: the symbolic derivation
may keep them as symbols, but compilation substitutes the model's numbers and
CasADi folds the constants, so every function takes states only. Re-derive
(cheap, cached) to change a parameter.

Functions (inputs → outputs, all column vectors of length nq unless noted):

* ``mass_matrix(q) → D`` (nq×nq), ``coriolis_matrix(q, dq) → C`` (nq×nq),
  ``gravity(q) → c``, ``bias(q, dq) → h + c``;
* ``inverse_dynamics(q, dq, ddq) → tau``: the recursive Newton–Euler
  algorithm in SX (:func:`rnea_function`, the spatial-vector algebra of
  :mod:`symfish.compile.rnea` on the derivation's numeric parameters): no
  SymEngine at all, 2–6× fewer instructions than the Lagrangian AD and the
  fastest form for batched use;
* ``inverse_dynamics_lagrange(q, dq, ddq) → tau``: CasADi AD of the
  Lagrangian ``L = T − P``, an independent route (tests check the three
  routes — RNEA, Lagrangian AD, symbolic D, C, c — agree). Interpreted only:
  not in :data:`FUNCTION_NAMES`, so not in the C export or the JIT library;
* ``forward_dynamics(q, dq, tau) → ddq``: a linear solve with D through its
  LDLᵀ factorisation (D is positive definite; backward stable, unlike an
  unpivoted QR), not a symbolic inverse;
* ``energy(q, dq) → (T, P)``: kinetic and potential energy (J);
* ``link_poses(q) → (origin, rotation, com, centre)``: world positions of each
  frame origin, COM and geometric centre (3×(n+1), m), rotations (3×3(n+1));
* ``jacobians(q) → (Jv_com, Jw, Jv_centre)``: world-frame Jacobians stacked per
  link (3(n+1)×nq);
* 6-DOF base only, ``inverse_dynamics_body(qj, u, du, up, w) → (tau, twists)``: the RNEA in
  the head's own frame (:func:`symfish.compile.rnea.rnea_body_chain`), what the
  6-DOF swim evaluates; interpreted only, like ``inverse_dynamics_lagrange``; and its forward
  form ``forward_dynamics_body(qj, u, tau, up, w, f_u) → du`` (the articulated-body algorithm,
  :func:`symfish.compile.aba.aba_body_chain`), what a servo-driven 6-DOF swim evaluates.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import symengine as se

from symfish.compile.aba import aba_body_chain
from symfish.compile.functionset import Dynamics
from symfish.compile.native import NATIVE_MIN_JOINTS, NativeChain
from symfish.compile.rnea import rnea_body_chain, rnea_chain
from symfish.compile.spatial_algebra import LinkBody
from symfish.compile.translate import to_casadi
from symfish.derive.dynamics import SymbolicDynamics, potential_energy

__all__ = ["compile_dynamics", "christoffel_ad", "rnea_function", "FUNCTION_NAMES", "SYMBOLIC_H_MAX_JOINTS"]

FUNCTION_NAMES = (
    "mass_matrix",
    "coriolis_matrix",
    "gravity",
    "bias",
    "inverse_dynamics",
    "forward_dynamics",
    "energy",
    "link_poses",
    "jacobians",
)


def _flat(matrices: tuple[se.DenseMatrix, ...]) -> list[se.Basic]:
    return [e for M in matrices for e in M]


def _kinetic_energy(sym: SymbolicDynamics) -> se.Basic:
    kin, dq = sym.kin, se.DenseMatrix(list(sym.kin.dq))
    T = se.Integer(0)
    for i, body in enumerate(sym.params.bodies):
        v, w, vc = kin.Jv_com[i] * dq, kin.Jw_body[i] * dq, kin.Jv_centre[i] * dq
        T += body.mass * (v.T * v)[0] + (w.T * body.inertia * w)[0]
        T += sum((body.added_mass[k] * vc[k] ** 2 + body.added_inertia[k] * w[k] ** 2 for k in range(3)), se.Integer(0))
    return T / 2


#: up to this many joints ``h`` is translated from the symbolic ``SymbolicDynamics.h``
#: (smaller code: 363 vs 514 instructions for the paper fish's ``bias``, +15 ms of CSE);
#: beyond it AD of D is smaller and far cheaper to build (n = 6: 4317 vs 5242, 0.1 vs 0.85 s)
SYMBOLIC_H_MAX_JOINTS = 3


def _upper(D: se.DenseMatrix) -> list[se.Basic]:
    """Upper triangle of a symmetric matrix, row by row."""
    return [D[i, j] for i in range(D.rows) for j in range(i, D.cols)]


def _symmetric(upper: ca.SX, nq: int) -> tuple[ca.SX, dict[tuple[int, int], int]]:
    """The full symmetric matrix from its upper triangle (exactly symmetric), and the index map."""
    index, D, k = {}, ca.SX(nq, nq), 0
    for i in range(nq):
        for j in range(i, nq):
            index[i, j] = index[j, i] = k
            D[i, j] = D[j, i] = upper[k]
            k += 1
    return D, index


def christoffel_ad(upper: ca.SX, q: ca.SX, dq: ca.SX) -> tuple[ca.SX, ca.SX]:
    """``(C, h)`` by CasADi AD from the upper triangle of D(q) (SX column, row by row).

    ``C = ½ (Ḋ + ∂(D q̇)/∂q − ∂(D q̇)/∂qᵀ)`` with ``Ḋ = Σ_k ∂D/∂q_k q̇_k``, both
    contractions of one derivative tensor ``∂D_ij/∂q_k`` (upper triangle only);
    ``Ḋ − 2C = ∂(D q̇)/∂qᵀ − ∂(D q̇)/∂q`` is skew-symmetric by construction.
    ``h = C q̇ = ∂(D q̇)/∂q q̇ − ½ ∂(q̇ᵀ D q̇)/∂q`` (N·m or N) is formed by two
    directional derivatives, which is cheaper than ``C @ dq``.
    """
    nq = q.numel()
    D, index = _symmetric(upper, nq)
    dD = ca.jacobian(upper, q)  # (nq(nq+1)/2, nq): row (i, j), column k
    Ddot, _ = _symmetric(dD @ dq, nq)
    # row i of ∂(D q̇)/∂q: Σ_j q̇_j ∂D_ij/∂q
    Jb = ca.vertcat(*[dq.T @ ca.vertcat(*[dD[index[i, j], :] for j in range(nq)]) for i in range(nq)])
    C = (Ddot + Jb - Jb.T) / 2
    b = D @ dq
    h = ca.jtimes(b, q, dq) - ca.jtimes(b, q, dq, True) / 2
    return C, h


def chain_numbers(sym: SymbolicDynamics) -> tuple[list, list[LinkBody]]:
    """``sym``'s DH rows and link bodies in numbers (symbols replaced by their values)."""
    values = sym.params.values

    def value(e: object) -> float:
        e = se.sympify(e)
        return float(e.subs({s: values[s] for s in e.free_symbols if s in values}) if e.free_symbols else e)

    def num(m: object) -> np.ndarray:
        entries = list(m) if isinstance(m, (tuple, se.DenseMatrix)) else [m]
        return np.array([value(e) for e in entries])

    dh = [tuple(float(v) for v in num(row)) for row in sym.params.dh]
    bodies = [
        LinkBody(
            float(num(b.mass)[0]),
            tuple(num(b.com)),
            num(b.inertia).reshape(3, 3),
            tuple(num(b.centre)),
            tuple(num(b.added_mass)),
            tuple(num(b.added_inertia)),
            float(num(b.weight)[0]),
            float(num(b.buoyancy)[0]),
            tuple(num(b.buoyancy_offset)),
        )
        for b in sym.params.bodies
    ]
    return dh, bodies


def rnea_function(sym: SymbolicDynamics, name: str = "inverse_dynamics", body_frame: bool = False) -> ca.Function:
    """``name(q, dq, ddq) → tau`` (N, N·m) by recursive Newton–Euler on ``sym``'s parameters.

    ``body_frame`` (a 6-DOF base): the head-frame form ``(qj, u, du, up, w) → (tau, twists)`` of
    :func:`symfish.compile.rnea.rnea_body_chain` instead.

    :func:`symfish.compile.rnea.rnea_chain` (the assembly ``build_rnea`` uses), fed
    from the derivation's :class:`~symfish.derive.params.ChainParameters`
    (symbols replaced by their values) instead of a model file: per link the
    rigid body plus the entrained water as one constant 6×6 spatial inertia,
    the weight ``w_i`` (N) along world −z at the COM.
    """
    dh, bodies = chain_numbers(sym)
    if body_frame:
        return rnea_body_chain(dh, bodies, name)
    return rnea_chain(sym.base, dh, bodies, name)


def _translated(sym: SymbolicDynamics, q: ca.SX, dq: ca.SX) -> dict[str, object]:
    """The pieces :func:`compile_dynamics` assembles, translated from the symbolic derivation (one CSE pass)."""
    nq, n_links, kin = sym.n_q, len(sym.params.bodies), sym.kin
    symbols: dict[str, object] = {str(k): v for k, v in sym.params.values.items()}
    symbols.update({str(s): q[i] for i, s in enumerate(kin.q)})
    symbols.update({str(s): dq[i] for i, s in enumerate(kin.dq)})
    groups = {
        "D": _upper(sym.D),
        "c": list(sym.c),
        "h": list(sym.h) if len(sym.params.dh) <= SYMBOLIC_H_MAX_JOINTS and sym.base == "planar" else [],
        "T": [_kinetic_energy(sym)],
        "P": [potential_energy(kin, sym.params)],
        "origin": _flat(tuple(T[:3, 3] for T in kin.frames)),
        "rotation": _flat(tuple(T[:3, :3].T for T in kin.frames)),  # column-major 3×3 blocks
        "com": _flat(kin.com),
        "centre": _flat(kin.centre),
        "Jv_com": _flat(tuple(J.T for J in kin.Jv_com)),
        "Jw_body": _flat(tuple(J.T for J in kin.Jw_body)),
        "Jv_centre_body": _flat(tuple(J.T for J in kin.Jv_centre)),
    }
    sizes = {k: len(v) for k, v in groups.items()}
    flat = to_casadi([e for v in groups.values() for e in v], symbols)
    sx, start = {}, 0
    for key, size in sizes.items():
        sx[key] = ca.vertcat(*flat[start : start + size]) if size else None
        start += size
    R = [ca.reshape(sx["rotation"][9 * i : 9 * i + 9], 3, 3) for i in range(n_links)]

    def stack(key: str) -> list[ca.SX]:
        return [ca.reshape(sx[key][3 * nq * i : 3 * nq * (i + 1)], 3, nq) for i in range(n_links)]

    return {
        "D": sx["D"],
        "c": sx["c"],
        "h": sx["h"],
        "T": sx["T"],
        "P": sx["P"],
        "R": R,
        "origin": ca.reshape(sx["origin"], 3, n_links),
        "com": ca.reshape(sx["com"], 3, n_links),
        "centre": ca.reshape(sx["centre"], 3, n_links),
        "Jv_com": ca.vertcat(*stack("Jv_com")),
        "Jw": ca.vertcat(*[R[i] @ J for i, J in enumerate(stack("Jw_body"))]),
        "Jv_centre": ca.vertcat(*[R[i] @ J for i, J in enumerate(stack("Jv_centre_body"))]),
    }


def _native(sym: SymbolicDynamics, q: ca.SX, dq: ca.SX, ddq: ca.SX) -> dict[str, object]:
    """The same pieces built in SX from the chain's numbers (:mod:`symfish.compile.native`)."""
    chain = NativeChain(sym.base, *chain_numbers(sym), q, dq, ddq)
    R = chain.rotations
    return {
        "D": chain.mass_upper(),
        "c": chain.at(0.0, 0.0),
        "h": None,
        "bias": chain.at(None, 0.0),
        "T": chain.kinetic_energy(),
        "P": chain.potential_energy(),
        "R": R,
        "origin": ca.horzcat(*chain.origins),
        "com": ca.horzcat(*chain.points("com")),
        "centre": ca.horzcat(*chain.points("centre")),
        "Jv_com": ca.vertcat(*[ca.jacobian(p, q) for p in chain.points("com")]),
        "Jw": ca.vertcat(*[R[i] @ J for i, J in enumerate(chain.body_jacobians(None))]),
        "Jv_centre": ca.vertcat(*[R[i] @ J for i, J in enumerate(chain.body_jacobians("centre"))]),
    }


def compile_dynamics(sym: SymbolicDynamics, native: bool | None = None) -> Dynamics:
    """Translate a derivation to SX (one CSE pass) and build the named functions.

    Only D (upper triangle), c, T, P and the kinematics go through SymEngine's
    CSE; C is built from the translated D by CasADi AD
    (:func:`christoffel_ad`), which is far cheaper than translating the
    symbolic C (``sym.C`` stays available for display). ``h`` in ``bias``
    is the symbolic ``sym.h`` for planar chains of up to
    :data:`SYMBOLIC_H_MAX_JOINTS` joints, the AD ``h`` beyond; on a 6-DOF
    base ``bias`` is the recursive Newton–Euler ``inverse_dynamics(q, q̇, 0)``
    (the same ``h + c``: 1.3 k instructions for paper_fish_3d against 14 k by
    AD of its Euler-angle D). Chains of :data:`symfish.compile.native.NATIVE_MIN_JOINTS`
    joints or more skip the translation: the same functions are built in SX
    from the chain's numbers (:mod:`symfish.compile.native`; ``bias`` by RNEA).
    ``native`` forces one route (None: by the number of joints).
    """
    nq = sym.n_q
    q, dq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq)
    ddq, tau = ca.SX.sym("ddq", nq), ca.SX.sym("tau", nq)
    native = len(sym.params.dh) >= NATIVE_MIN_JOINTS if native is None else native
    parts = _native(sym, q, dq, ddq) if native else _translated(sym, q, dq)
    D, _ = _symmetric(parts["D"], nq)
    C, h = christoffel_ad(parts["D"], q, dq)
    h = parts["h"] if parts["h"] is not None else h
    c, T, Pe, R, rnea = parts["c"], parts["T"], parts["P"], parts["R"], rnea_function(sym)
    L = T - Pe
    g_dq = ca.gradient(L, dq)
    tau_ad = ca.jtimes(g_dq, dq, ddq) + ca.jtimes(g_dq, q, dq) - ca.gradient(L, q)
    if native:
        bias = parts["bias"]
    else:
        bias = h + c if sym.base == "planar" else rnea(q, dq, ca.SX.zeros(nq))
    ldl_d, ldl_lt, ldl_p = ca.ldl(D)
    F = ca.Function
    fns = [
        F("mass_matrix", [q], [D], ["q"], ["D"]),
        F("coriolis_matrix", [q, dq], [C], ["q", "dq"], ["C"]),
        F("gravity", [q], [c], ["q"], ["c"]),
        F("bias", [q, dq], [bias], ["q", "dq"], ["bias"]),
        rnea,
        F("inverse_dynamics_lagrange", [q, dq, ddq], [tau_ad], ["q", "dq", "ddq"], ["tau"]),
        F(
            "forward_dynamics",
            [q, dq, tau],
            [ca.ldl_solve(tau - bias, ldl_d, ldl_lt, ldl_p)],
            ["q", "dq", "tau"],
            ["ddq"],
        ),
        F("energy", [q, dq], [T, Pe], ["q", "dq"], ["T", "P"]),
        F(
            "link_poses",
            [q],
            [parts["origin"], ca.horzcat(*R), parts["com"], parts["centre"]],
            ["q"],
            ["origin", "rotation", "com", "centre"],
        ),
        F("jacobians", [q], [parts["Jv_com"], parts["Jw"], parts["Jv_centre"]], ["q"], ["Jv_com", "Jw", "Jv_centre"]),
    ]
    if sym.base == "6dof":
        fns.append(rnea_function(sym, "inverse_dynamics_body", body_frame=True))
        fns.append(aba_body_chain(*chain_numbers(sym)))
    return Dynamics(sym.model_name, sym.base, sym.kin.names, len(sym.params.dh), {f.name(): f for f in fns})
