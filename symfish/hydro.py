"""Hydrodynamic generalised forces on the swimming chain (SPEC §9).

What is modelled, and what is not (so nothing is counted twice)
----------------------------------------------------------------
The compiled dynamics (:mod:`symfish.compile.functions`) already carry the
*ideal-fluid reactive* load: each link's entrained water, lateral added mass
``m_a = Cm · ¼ π ρ s² · ℓ`` at its geometric centre plus the yaw inertia
``m_a ℓ² / 12`` of that strip, no added mass along the axis. Its Lagrangian
gives exactly Lighthill's ``−d/dt ∫ m w n da`` (and the Munk moments) link by
link, so it lives in ``D`` and ``C``. This module adds the two things the
Lagrangian cannot produce:

1. **Trailing-edge reactive force** of large-amplitude elongated-body theory
   (Lighthill 1971; Candelier, Boyer & Leroyer, JFM 2011; Porez, Boyer &
   Ijspeert, IJRR 2014): the water shed at the caudal fin carries momentum
   away, giving, at the tail tip,

   ``F_te = −m u w_n + ½ m |w_n|² τ``,  ``m = Cm · ¼ π ρ s_tail²`` (kg/m),

   with ``τ`` the unit tangent of the last link pointing headward (its frame's
   x axis), ``u = v·τ`` and ``w_n = v − u τ`` the tangential and normal
   velocity of the tip relative to still water. For small amplitudes its
   period mean is Lighthill's thrust ``½ m mean(W² − U² h_x²)`` (SPEC §3).

2. **Resistive forces** per link, per unit length, at each of ``gauss_points``
   Gauss–Legendre stations along the link axis (``centre ± s · τ``):

   - normal (pressure) drag ``f_n = −½ ρ Cd s |v_n| v_n``,
   - tangential skin friction ``f_t = −½ ρ Cf (π s) |u| u τ``: wetted
     perimeter taken as ``π s`` (a circular section of diameter ``s``; the
     model has no body width — an assumption, absorbed into Cf).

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

Runtime coefficients: with ``coefficients=True`` the Function takes a third
input ``c`` = (``added_mass``, ``drag``, ``friction``, ``trailing_edge``) —
Cm (in the trailing-edge mass), Cd, Cf and a dimensionless scale of the
trailing-edge force (1 = Lighthill's) — instead of the model file's values,
so one compiled swim serves every value; :func:`default_coefficients` is the
model file's vector. (Cm also scales the added mass inside ``D`` and ``C``:
:mod:`symfish.swim.coefficients` handles that part.)

Assumptions: still water; each link is straight with constant span; no
interaction between links other than through the chain; no vortex-induced
lift other than the trailing-edge term; the head's blunt nose has no extra
form drag (Cf covers the axial drag). Written for planar and 6-DOF bases
(``w_n`` is the full normal velocity vector); tested on planar ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.functions import Dynamics
from symfish.errors import BadValue, SimulationError
from symfish.model import FishModel

__all__ = ["HydroOptions", "build_hydro", "build_hydro_terms", "trailing_edge_mass",
           "COEFFICIENT_NAMES", "default_coefficients"]

#: the runtime hydrodynamic coefficients, in the order of the ``c`` input
COEFFICIENT_NAMES = ("added_mass", "drag", "friction", "trailing_edge")


def default_coefficients(model: FishModel) -> np.ndarray:
    """The model file's coefficient vector (Cm, Cd, Cf, trailing-edge scale; the scale defaults to 1)."""
    w = model.water
    return np.array([w.added_mass_coefficient, w.drag_coefficient, w.friction_coefficient, w.trailing_edge_scale])


@dataclass(frozen=True)
class HydroOptions:
    """Switches of the hydrodynamic model.

    ``trailing_edge``, ``drag``, ``friction`` enable each term;
    ``gauss_points`` stations per link (1–5); ``eps_m_s`` the |v|
    regularisation (m/s).
    """

    trailing_edge: bool = True
    drag: bool = True
    friction: bool = True
    gauss_points: int = 3
    eps_m_s: float = 1e-3


def trailing_edge_mass(model: FishModel) -> float:
    """Added mass per unit length at the caudal fin, ``Cm · ¼ π ρ s_tail²`` (kg/m), times the file's
    ``trailing_edge_scale`` (default 1) — the mass the trailing-edge force uses."""
    w = model.water
    m = w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3 * model.links[-1].span_m ** 2
    return m if w.trailing_edge_scale == 1.0 else m * w.trailing_edge_scale


def _link_loads(model: FishModel, opts: HydroOptions, i: int, vc: ca.SX, dtau: ca.SX,
                tau: ca.SX, cd: float | ca.SX, cf: float | ca.SX) -> tuple[ca.SX, ca.SX]:
    """Resultant ``Σ f ds`` (N) and first moment ``Σ s f ds`` (N·m) of link i's resistive load.

    A station at ``s`` along the axis moves at ``v = v_c + s τ̇``; the
    generalised force of the load is ``J_cᵀ Σ f ds + J_τᵀ Σ s f ds``.
    """
    link, water = model.links[i], model.water
    rho, eps2 = water.density_kg_m3, opts.eps_m_s ** 2
    nodes, weights = np.polynomial.legendre.leggauss(opts.gauss_points)
    half = link.length_m / 2.0
    F, M = ca.SX.zeros(3), ca.SX.zeros(3)
    for xi, wi in zip(nodes, weights, strict=True):
        s, ds = float(xi * half), float(wi * half)
        v = vc + s * dtau
        u = ca.dot(v, tau)
        vn = v - u * tau
        f = ca.SX.zeros(3)
        if opts.drag:
            speed = ca.sqrt(ca.dot(vn, vn) + eps2)
            f += -0.5 * rho * cd * link.span_m * speed * vn
        if opts.friction:
            perim = math.pi * link.span_m
            f += -0.5 * rho * cf * perim * ca.sqrt(u * u + eps2) * u * tau
        F += f * ds
        M += f * (s * ds)
    return F, M


def _terms(model: FishModel, dyn: Dynamics, opts: HydroOptions,
           q: ca.SX, dq: ca.SX, c: ca.SX | None = None) -> dict[str, ca.SX]:
    """Generalised forces of each term (nq each) and the world trailing-edge force.

    ``c``: runtime coefficients (:data:`COEFFICIENT_NAMES`), None for the model file's.
    """
    if not 1 <= opts.gauss_points <= 5:
        raise SimulationError("invalid hydrodynamic options",
                              [BadValue("gauss_points", opts.gauss_points, "integer in 1..5")])
    _origin, rot, _com, centre = dyn.link_poses(q)
    n = len(model.links) - 1
    taus = [rot[:, 3 * i] for i in range(n + 1)]  # link axes (frame x), headward
    geometry = ca.vertcat(*[ca.vertcat(centre[:, i], taus[i]) for i in range(n + 1)])
    rates = ca.jtimes(geometry, q, dq)  # (v_c, τ̇) of every link
    w = model.water
    cd, cf = (w.drag_coefficient, w.friction_coefficient) if c is None else (c[1], c[2])
    loads = {"Q_drag": [], "Q_friction": []}
    for key, on in (("Q_drag", opts.drag), ("Q_friction", opts.friction)):
        one = HydroOptions(False, key == "Q_drag", key == "Q_friction",
                           opts.gauss_points, opts.eps_m_s)
        for i in range(n + 1):
            vc, dtau = rates[6 * i:6 * i + 3], rates[6 * i + 3:6 * i + 6]
            F, M = _link_loads(model, one, i, vc, dtau, taus[i], cd, cf) if on else (ca.SX.zeros(3),) * 2
            loads[key] += [F, M]
    Q_drag = ca.jtimes(geometry, q, ca.vertcat(*loads["Q_drag"]), True)
    Q_fric = ca.jtimes(geometry, q, ca.vertcat(*loads["Q_friction"]), True)
    # trailing edge: tip = centre − (ℓ/2) τ of the last link
    half = model.links[n].length_m / 2.0
    tau = taus[n]
    v = rates[6 * n:6 * n + 3] - half * rates[6 * n + 3:6 * n + 6]
    u = ca.dot(v, tau)
    wn = v - u * tau
    m = trailing_edge_mass(model)
    if c is not None:  # Cm c[0] instead of the file's, times the trailing-edge scale c[3]
        m = c[0] * c[3] * 0.25 * math.pi * w.density_kg_m3 * model.links[-1].span_m ** 2
    F_te = -m * u * wn + 0.5 * m * ca.dot(wn, wn) * tau
    if not opts.trailing_edge:
        F_te = ca.SX.zeros(3)
    tip = centre[:, n] - half * tau
    Q_te = ca.jtimes(tip, q, F_te, True)
    return {"Q_te": Q_te, "Q_drag": Q_drag, "Q_friction": Q_fric, "F_te": F_te}


def build_hydro(model: FishModel, dyn: Dynamics,
                options: HydroOptions | None = None, coefficients: bool = False) -> ca.Function:
    """Named ``casadi.Function`` "hydro_forces" ``(q, dq) → Q``, or ``(q, dq, c) → Q`` with ``coefficients``.

    ``q`` (m, rad), ``dq`` (m/s, rad/s), ``Q`` (N for base translations,
    N·m for rotations and joints): the generalised hydrodynamic force of the
    trailing-edge reactive term plus drag and friction (module docstring).
    """
    opts = options or HydroOptions()
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    c = ca.SX.sym("c", len(COEFFICIENT_NAMES)) if coefficients else None
    t = _terms(model, dyn, opts, q, dq, c)
    Q = t["Q_te"] + t["Q_drag"] + t["Q_friction"]
    if c is None:
        return ca.Function("hydro_forces", [q, dq], [Q], ["q", "dq"], ["Q"])
    return ca.Function("hydro_forces", [q, dq, c], [Q], ["q", "dq", "c"], ["Q"])


def build_hydro_terms(model: FishModel, dyn: Dynamics,
                      options: HydroOptions | None = None) -> ca.Function:
    """Diagnostics "hydro_terms" ``(q, dq) → (Q_te, Q_drag, Q_friction, F_te, power)``.

    Each ``Q_*`` (nq) is one term's generalised force; ``F_te`` (3) the
    world-frame trailing-edge force (N); ``power`` (W) = ``Qᵀ dq``, the rate
    of work of the water on the fish (negative when the fish works on it).
    """
    opts = options or HydroOptions()
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    t = _terms(model, dyn, opts, q, dq)
    power = ca.dot(t["Q_te"] + t["Q_drag"] + t["Q_friction"], dq)
    names = ["Q_te", "Q_drag", "Q_friction", "F_te"]
    return ca.Function("hydro_terms", [q, dq], [t[k] for k in names] + [power],
                       ["q", "dq"], names + ["power"])
