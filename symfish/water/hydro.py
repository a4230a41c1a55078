"""Hydrodynamic generalised forces on the swimming chain (SPEC §9).

What is modelled, and what is not (so nothing is counted twice)
----------------------------------------------------------------
Each link's section has two extents, ``(s_y, s_z) = Link.section_m`` along
its frame's y and z axes (``span_m`` is ``s_z``; a round section has
``s_y = s_z``, the planar models' case). The compiled dynamics
(:mod:`symfish.compile.functions`) already carry the *ideal-fluid reactive*
load: each link's entrained water at its ``centre_m`` — added mass
``m_y = Cm · ¼ π ρ s_z² · ℓ`` for motion along y, ``m_z = Cm · ¼ π ρ s_y² · ℓ``
(ℓ the link's wetted length, ``Link.wetted_m``: the whole link unless its file says)
along z, none along the axis; the inertia of those strips about z and y
(``m_y ℓ²/12``, ``m_z ℓ²/12``) and, for a non-round (elliptic) section, the
roll added inertia ``Cm π ρ (a² − b²)²/8 · ℓ`` (:func:`symfish.derive.params.entrained_water`).
Its Lagrangian gives exactly Lighthill's ``−d/dt ∫ m w n da`` (and the Munk
moments) link by link, so it lives in ``D`` and ``C``; so do the hydrostatics
(weight at each COM, buoyancy ``ρ g V`` at each centre of buoyancy). This
module adds what the Lagrangian cannot produce:

1. **Trailing-edge reactive force** of large-amplitude elongated-body theory
   (Lighthill 1971; Candelier, Boyer & Leroyer, JFM 2011; Porez, Boyer &
   Ijspeert, IJRR 2014): the water shed at the caudal fin carries momentum
   away, giving, at the tail tip,

   ``F_te = −u M w_n + ½ (w_nᵀ M w_n) τ``,  ``M = m_y e_y e_yᵀ + m_z e_z e_zᵀ``,

   ``m_y = Cm · ¼ π ρ s_z²``, ``m_z = Cm · ¼ π ρ s_y²`` (kg/m) the tail
   section's added masses, ``e_y``, ``e_z`` its frame's axes, ``τ`` the unit
   tangent of the last link pointing headward (its frame's x axis),
   ``u = v·τ`` and ``w_n = v − u τ`` the tangential and normal velocity of
   the tip relative to still water. Round section: ``M w_n = m w_n``, the
   planar form ``−m u w_n + ½ m |w_n|² τ``. For small amplitudes its period
   mean is Lighthill's thrust ``½ m mean(W² − U² h_x²)`` (SPEC §3).

2. **Resistive forces** per link, per unit length, at each of ``gauss_points``
   Gauss–Legendre stations along the link axis (``centre ± s · τ``):

   - normal (pressure) drag on the extent projected across the flow:
     ``f_n = −½ ρ Cd √(s_z² v_y² + s_y² v_z²) v_n`` (``v_y``, ``v_z`` the
     normal velocity's components on the frame's y and z): moving along y a
     section meets its extent along z, along z its extent along y; round:
     ``−½ ρ Cd s |v_n| v_n``;
   - tangential skin friction ``f_t = −½ ρ Cf P |u| u τ`` on the section's
     perimeter P (an ellipse of the two extents, :func:`perimeter_m`; round:
     ``π s``); with ``[water] friction_law = "laminar"`` the
     Reynolds-dependent Blasius law instead, ``Cf = C · 0.664/√Re_x``
     (force ∝ U^1.5; :mod:`symfish.water.skin_friction`);
   - roll drag of a non-round section, ``M_x = −¼ ρ Cd (a² − b²)² |ω_x| ω_x``
     per unit length (a, b the half-extents; the cross-flow drag on the
     edges of a turning flat section; zero for a round one).

   ``|·|`` is regularised as ``√(v² + ε²)`` (ε = ``eps_m_s``, default
   1 mm/s) so the forces are smooth for the optimiser; the error is below
   ε·|v| per unit ½ρCd s.

Every point force ``F`` at world point ``p(q)`` is mapped to generalised
forces with its point Jacobian, ``Q = Σ J_p(q)ᵀ F``, ``J_p = ∂p/∂q`` built by
CasADi AD through ``dyn.link_poses`` (exact, and independent of the stacked
``jacobians`` output). A station ``s`` along link i is ``p = c_i + s τ_i``,
so its velocity is ``v_c + s τ̇`` and the link's stations contribute
``J_cᵀ Σ f ds + J_τᵀ Σ s f ds``: one forward and one reverse AD sweep for the
whole chain. Coefficients ``ρ, Cm, Cd, Cf`` come from the
model file's ``[water]`` table (its ``source`` names their origin).

Each of these is a term of :mod:`symfish.water.terms`; this module only
assembles the model's list of terms (:func:`symfish.water.registry.model_terms`)
into the world-frame generalised forces, the link-frame wrenches and the
diagnostics, so the three agree by construction.

Runtime coefficients: with ``coefficients=True`` the Function takes a third
input ``c``, the model's coefficient records' values in their order
(:func:`symfish.water.records.coefficient_names`; a model naming no optional
term: ``added_mass``, ``drag``, ``friction``, ``trailing_edge`` — Cm (in the
trailing-edge mass), Cd, Cf and a dimensionless scale of the trailing-edge
force, 1 = Lighthill's) instead of the model file's values, so one compiled
swim serves every value; :func:`default_coefficients` is the model file's
vector. (Cm also scales the added mass inside ``D`` and ``C``:
:mod:`symfish.swim.coefficients` handles that part.)

Assumptions: still water; each link is straight with a constant elliptic
section; no interaction between links other than through the chain; no
vortex-induced lift other than the trailing-edge term (no lift on a section
at an angle of attack to its axis); the head's blunt nose has no extra form
drag (Cf covers the axial drag). Planar and 6-DOF bases share every formula;
tests/swim/test_swim_3d.py checks the 6-DOF swim (planar equivalence,
righting periods, sinking speed against the analytic terminal velocity).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.functionset import Dynamics
from symfish.infra.errors import BadValue, SimulationError
from symfish.model.fish import FishModel
from symfish.water.records import coefficient_names, default_coefficients
from symfish.water.registry import model_terms
from symfish.water.terms import (
    Coefs,
    DistributedTerm,
    LinkMotion,
    PointTerm,
    RollTerm,
    Term,
    perimeter_m,
    trailing_edge_masses,
)

__all__ = [
    "HydroOptions",
    "build_hydro",
    "build_hydro_terms",
    "build_link_water",
    "trailing_edge_mass",
    "trailing_edge_masses",
    "perimeter_m",
    "COEFFICIENT_NAMES",
    "default_coefficients",
    "coefficient_names",
]

#: today's runtime coefficients, in the order of the ``c`` input of a model naming no optional term
COEFFICIENT_NAMES = ("added_mass", "drag", "friction", "trailing_edge")


@dataclass(frozen=True)
class HydroOptions:
    """Switches of the hydrodynamic model.

    ``trailing_edge``, ``drag``, ``friction`` enable each group of terms (a
    term's ``switch``); ``gauss_points`` stations per link (1–5); ``eps_m_s``
    the |v| regularisation (m/s).
    """

    trailing_edge: bool = True
    drag: bool = True
    friction: bool = True
    gauss_points: int = 3
    eps_m_s: float = 1e-3


def trailing_edge_mass(model: FishModel) -> float:
    """Added mass per unit length at the caudal fin for motion along its frame's y, ``Cm · ¼ π ρ s_tail²``
    (kg/m), times the file's ``trailing_edge_scale`` (default 1) — the mass the in-plane trailing-edge
    force uses (:func:`trailing_edge_masses` gives both directions)."""
    return trailing_edge_masses(model)[0]


def _active(model: FishModel, opts: HydroOptions) -> list[Term]:
    if not 1 <= opts.gauss_points <= 5:
        raise SimulationError(
            "invalid hydrodynamic options", [BadValue("gauss_points", opts.gauss_points, "integer in 1..5")]
        )
    return [t for t in model_terms(model) if t.switch is None or getattr(opts, t.switch)]


def _groups(terms: list[Term]) -> dict[str, list[Term]]:
    """Terms by diagnostics group, in order of first appearance; every core group present."""
    out: dict[str, list[Term]] = {"te": [], "drag": [], "friction": []}
    for t in terms:
        if not isinstance(t, DistributedTerm | PointTerm | RollTerm):
            continue
        out.setdefault(t.group, []).append(t)
    return out


def _distributed(
    model: FishModel, opts: HydroOptions, terms: list[Term], k: LinkMotion, c: Coefs
) -> tuple[ca.SX, ca.SX]:
    """Resultant ``Σ f ds`` (N) and first moment ``Σ s f ds`` (N·m) of the distributed ``terms`` on a link.

    A station at ``s`` along the axis moves at ``v = v_c + s τ̇``; the
    generalised force of the load is ``J_cᵀ Σ f ds + J_τᵀ Σ s f ds``.
    """
    terms = [t for t in terms if isinstance(t, DistributedTerm) and t.applies(model, k.index)]
    F, M = ca.SX.zeros(3), ca.SX.zeros(3)
    if not terms:
        return F, M
    eps2, tau = opts.eps_m_s**2, k.frame[0]
    nodes, weights = np.polynomial.legendre.leggauss(opts.gauss_points)
    half = k.link.wetted_m / 2.0
    for xi, wi in zip(nodes, weights, strict=True):
        s, ds = float(xi * half), float(wi * half)
        v = k.velocity(s)
        u = ca.dot(v, tau)
        vn = v - u * tau
        f = ca.SX.zeros(3)
        for t in terms:
            f += t.station(model, k, v, u, vn, c, eps2)
        F += f * ds
        M += f * (s * ds)
    return F, M


@dataclass(frozen=True)
class _World:
    """The chain's world geometry: ``geometry`` = (centre, τ) of every link, then e_y of each non-round
    link; ``rates`` its time derivative; ``motions`` each link as a term sees it."""

    geometry: ca.SX
    rates: ca.SX
    centres: ca.SX
    flat: list[int]
    motions: list[LinkMotion]


def _world(model: FishModel, dyn: Dynamics, q: ca.SX, dq: ca.SX) -> _World:
    _origin, rot, _com, centre = dyn.link_poses(q)
    n = len(model.links) - 1
    taus = [rot[:, 3 * i] for i in range(n + 1)]  # link axes (frame x), headward
    frames = [(rot[:, 3 * i], rot[:, 3 * i + 1], rot[:, 3 * i + 2]) for i in range(n + 1)]
    flat = [i for i, link in enumerate(model.links) if link.section_m[0] != link.section_m[1]]
    geometry = ca.vertcat(
        *[ca.vertcat(centre[:, i], taus[i]) for i in range(n + 1)], *[frames[i][1] for i in flat]
    )  # then e_y of each non-round link (roll)
    rates = ca.jtimes(geometry, q, dq)  # (v_c, τ̇) of every link, then ė_y
    dey = rates[6 * (n + 1) :]
    roll = {i: ca.dot(dey[3 * j : 3 * j + 3], frames[i][2]) for j, i in enumerate(flat)}  # ω_x = ė_y · e_z
    motions = [
        LinkMotion(i, link, frames[i], rates[6 * i : 6 * i + 3], rates[6 * i + 3 : 6 * i + 6], roll.get(i))
        for i, link in enumerate(model.links)
    ]
    return _World(geometry, rates, centre, flat, motions)


def _group_loads(model: FishModel, opts: HydroOptions, terms: list[Term], w: _World, c: Coefs) -> list[ca.SX]:
    """Loads on the geometry (:class:`_World`) of a group's distributed and roll terms.

    Roll: ``ω_x = ė_y · e_z``, so a moment ``M_x`` does power ``(M_x e_z) · ė_y``: its load on ``e_y``
    is ``M_x e_z``.
    """
    loads = []
    for k in w.motions:
        loads += list(_distributed(model, opts, terms, k, c))
    for i in w.flat:
        k, M = w.motions[i], ca.SX.zeros(1)
        for t in terms:
            if isinstance(t, RollTerm) and t.applies(model, i):
                M += t.roll(model, k.link, k.roll_rate, c, opts.eps_m_s)
        loads.append(k.frame[2] * M)
    return loads


def _points(
    model: FishModel, opts: HydroOptions, terms: list[Term], motions: list[LinkMotion], c: Coefs
) -> list[tuple[int, float, ca.SX]]:
    """``(link, offset, force)`` of each point term in ``terms``."""
    return [
        (k.index, *t.point(model, k, c, opts.eps_m_s))
        for t in terms
        if isinstance(t, PointTerm)
        for k in motions
        if t.applies(model, k.index)
    ]


def _along(s: float, x: ca.SX) -> ca.SX:
    """``s x``, written ``−(|s| x)`` when ``s < 0`` so that a sum with it is a difference (CasADi
    simplifies ``(a + b) − b`` to ``a``, not ``(a + b) + (−b)``: the tail tip's position and velocity)."""
    return -((-s) * x) if s < 0 else s * x


def _terms(
    model: FishModel,
    dyn: Dynamics,
    opts: HydroOptions,
    q: ca.SX,
    dq: ca.SX,
    c: ca.SX | None = None,
    fused: bool = False,
) -> dict[str, ca.SX]:
    """Generalised forces ``Q_<group>`` of each group of terms (nq each) and the world trailing-edge force.

    ``c``: runtime coefficients (:func:`coefficient_names`), None for the model file's.
    ``fused``: only their sum ``Q``, by one reverse sweep through the link geometry
    (a point force at ``c + s τ`` enters as ``F`` on ``c`` and ``s F`` on ``τ``);
    otherwise one sweep per group (and per point force).
    """
    groups = _groups(_active(model, opts))
    w, coefs = _world(model, dyn, q, dq), Coefs(model, c)
    loads = {g: _group_loads(model, opts, ts, w, coefs) for g, ts in groups.items()}
    points = {g: _points(model, opts, ts, w.motions, coefs) for g, ts in groups.items()}
    te = [F for (_i, _s, F) in points["te"]]
    F_te = te[0] if te else ca.SX.zeros(3)
    if fused:
        total = ca.vertcat(*loads["drag"])
        for g in list(groups)[2:]:  # friction, then the optional groups (te has no distributed loads)
            total += ca.vertcat(*loads[g])
        for g in groups:
            for i, s, F in points[g]:
                total[6 * i : 6 * i + 3] += F
                total[6 * i + 3 : 6 * i + 6] += _along(s, F)
        return {"Q": ca.jtimes(w.geometry, q, total, True)}
    out = {}
    for g in groups:
        Q = ca.jtimes(w.geometry, q, ca.vertcat(*loads[g]), True) if g != "te" else ca.SX.zeros(dyn.n_q)
        for i, s, F in points[g]:
            Q += ca.jtimes(w.centres[:, i] + _along(s, w.motions[i].frame[0]), q, F, True)
        out[f"Q_{g}"] = Q
    out["F_te"] = F_te
    return out


def _sum(t: dict[str, ca.SX]) -> ca.SX:
    """``Q_te + Q_drag + Q_friction`` (the planar figures' summation order), then the optional groups."""
    Q = t["Q_te"] + t["Q_drag"] + t["Q_friction"]
    for key in t:
        if key.startswith("Q_") and key not in ("Q_te", "Q_drag", "Q_friction"):
            Q += t[key]
    return Q


def build_hydro(
    model: FishModel, dyn: Dynamics, options: HydroOptions | None = None, coefficients: bool = False
) -> ca.Function:
    """Named ``casadi.Function`` "hydro_forces" ``(q, dq) → Q``, or ``(q, dq, c) → Q`` with ``coefficients``.

    ``q`` (m, rad), ``dq`` (m/s, rad/s), ``Q`` (N for base translations,
    N·m for rotations and joints): the generalised hydrodynamic force of the
    model's terms (module docstring); ``c`` its :func:`coefficient_names`.
    """
    opts = options or HydroOptions()
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    c = ca.SX.sym("c", len(coefficient_names(model))) if coefficients else None
    if model.base == "planar":  # one sweep per term: the planar figures' exact summation order
        Q = _sum(_terms(model, dyn, opts, q, dq, c))
    else:
        Q = _terms(model, dyn, opts, q, dq, c, fused=True)["Q"]
    if c is None:
        return ca.Function("hydro_forces", [q, dq], [Q], ["q", "dq"], ["Q"])
    return ca.Function("hydro_forces", [q, dq, c], [Q], ["q", "dq", "c"], ["Q"])


def build_hydro_terms(model: FishModel, dyn: Dynamics, options: HydroOptions | None = None) -> ca.Function:
    """Diagnostics "hydro_terms" ``(q, dq) → (Q_te, Q_drag, Q_friction, F_te, power[, Q_<term>...])``.

    Each ``Q_*`` (nq) is one group of terms' generalised force (``Q_drag``
    holds normal and roll drag; an optional term has its own ``Q_<name>``,
    after ``power``); ``F_te`` (3) the world-frame trailing-edge force (N);
    ``power`` (W) = ``Qᵀ dq``, the rate of work of the water on the fish
    (negative when the fish works on it).
    """
    opts = options or HydroOptions()
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    t = _terms(model, dyn, opts, q, dq)
    power = ca.dot(_sum(t), dq)
    names = ["Q_te", "Q_drag", "Q_friction", "F_te"]
    extra = [k for k in t if k not in names]
    return ca.Function(
        "hydro_terms",
        [q, dq],
        [t[k] for k in names] + [power] + [t[k] for k in extra],
        ["q", "dq"],
        names + ["power"] + extra,
    )


def build_link_water(model: FishModel, options: HydroOptions | None = None, coefficients: bool = False) -> ca.Function:
    """ "link_water" ``(twists[, c]) → w``: the same loads as :func:`build_hydro`, link by link.

    ``twists`` (6×(n+1), head first): each link's ``(ω, v)`` (rad/s, m/s of its
    frame origin) in its own frame; ``w`` (6×(n+1)): the water's wrench
    ``(n, f)`` on each link about its frame origin, in its frame (N·m, N) —
    the same terms as :func:`build_hydro`, each link's distributed loads, roll
    moment and point forces. In a link's frame its axes are constants (no
    rotation matrices, no Jacobians): what the 6-DOF swim feeds its head-frame
    Newton–Euler pass (:func:`symfish.compile.rnea.rnea_body_chain`); mapped to
    generalised forces it is ``hydro_forces`` (a test checks the two to rounding).
    """
    opts = options or HydroOptions()
    terms = _active(model, opts)
    n = len(model.links)
    nu = ca.SX.sym("twists", 6, n)
    c = ca.SX.sym("c", len(coefficient_names(model))) if coefficients else None
    coefs = Coefs(model, c)
    axes = (ca.DM([1.0, 0.0, 0.0]), ca.DM([0.0, 1.0, 0.0]), ca.DM([0.0, 0.0, 1.0]))
    columns = []
    for i, link in enumerate(model.links):
        omega, v = nu[:3, i], nu[3:, i]
        r_c = ca.DM(link.centre_m)
        k = LinkMotion(i, link, axes, v + ca.cross(omega, r_c), ca.cross(omega, axes[0]), omega[0], (omega, v, r_c))
        F, M = _distributed(model, opts, terms, k, coefs)
        moment = ca.cross(r_c, F) + ca.cross(axes[0], M)
        for t in terms:
            if isinstance(t, RollTerm) and t.applies(model, i):
                moment[0] += t.roll(model, link, omega[0], coefs, opts.eps_m_s)
        for _i, s, Fp in _points(model, opts, terms, [k], coefs):
            r_p = r_c + s * axes[0]
            F, moment = F + Fp, moment + ca.cross(r_p, Fp)
        columns.append(ca.vertcat(moment, F))
    ins, names = ([nu], ["twists"]) if c is None else ([nu, c], ["twists", "c"])
    return ca.Function("link_water", ins, [ca.horzcat(*columns)], names, ["w"])
