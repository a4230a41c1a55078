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
CasADi AD through ``dyn.link_poses`` (so it is exact and independent of the
stacked ``jacobians`` output). Coefficients ``ρ, Cm, Cd, Cf`` come from the
model file's ``[water]`` table (its ``source`` names their origin).

Assumptions: still water; each link is straight with constant span; no
interaction between links other than through the chain; no vortex-induced
lift other than the trailing-edge term; the head's blunt nose has no extra
form drag (Cf covers the axial drag). Planar and 6-DOF bases are both handled
(``w_n`` is the full normal velocity vector).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from symfish.compile.functions import Dynamics
from symfish.model import FishModel

__all__ = ["HydroOptions", "build_hydro", "build_hydro_terms", "trailing_edge_mass"]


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
    """Added mass per unit length at the caudal fin, ``Cm · ¼ π ρ s_tail²`` (kg/m)."""
    w = model.water
    return w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3 * model.links[-1].span_m ** 2


def _smooth_abs(v: ca.SX, eps: float) -> ca.SX:
    return ca.sqrt(v * v + eps * eps)


def _terms(model: FishModel, dyn: Dynamics, opts: HydroOptions,
           q: ca.SX, dq: ca.SX) -> dict[str, ca.SX]:
    """Generalised forces of each term (nq each) and the world trailing-edge force."""
    if not 1 <= opts.gauss_points <= 5:
        raise ValueError(f"gauss_points must be in 1..5, got {opts.gauss_points}")
    nq = dyn.n_q
    _origin, rot, _com, centre = dyn.link_poses(q)
    rho, water = model.water.density_kg_m3, model.water
    nodes, weights = np.polynomial.legendre.leggauss(opts.gauss_points)
    Q_drag, Q_fric = ca.SX.zeros(nq), ca.SX.zeros(nq)
    for i, link in enumerate(model.links):
        tau = rot[:, 3 * i]  # link axis (frame x), headward
        half = link.length_m / 2.0
        for xi, wi in zip(nodes, weights, strict=True):
            p = centre[:, i] + tau * (xi * half)
            J = ca.jacobian(p, q)
            v = J @ dq
            u = ca.dot(v, tau)
            vn = v - u * tau
            ds = wi * half  # quadrature weight × link half-length (m)
            if opts.drag:
                speed = _smooth_abs(ca.norm_2(vn), opts.eps_m_s)
                f_n = -0.5 * rho * water.drag_coefficient * link.span_m * speed * vn
                Q_drag += J.T @ (f_n * ds)
            if opts.friction:
                perim = math.pi * link.span_m
                speed = _smooth_abs(u, opts.eps_m_s)
                f_t = -0.5 * rho * water.friction_coefficient * perim * speed * u * tau
                Q_fric += J.T @ (f_t * ds)
    n = len(model.links) - 1
    tau = rot[:, 3 * n]
    tip = centre[:, n] - tau * (model.links[n].length_m / 2.0)
    J = ca.jacobian(tip, q)
    v = J @ dq
    u = ca.dot(v, tau)
    wn = v - u * tau
    m = trailing_edge_mass(model)
    F_te = -m * u * wn + 0.5 * m * ca.dot(wn, wn) * tau
    if not opts.trailing_edge:
        F_te = ca.SX.zeros(3)
    Q_te = J.T @ F_te
    return {"Q_te": Q_te, "Q_drag": Q_drag, "Q_friction": Q_fric, "F_te": F_te}


def build_hydro(model: FishModel, dyn: Dynamics,
                options: HydroOptions | None = None) -> ca.Function:
    """Named ``casadi.Function`` "hydro_forces" ``(q, dq) → Q``.

    ``q`` (m, rad), ``dq`` (m/s, rad/s), ``Q`` (N for base translations,
    N·m for rotations and joints): the generalised hydrodynamic force of the
    trailing-edge reactive term plus drag and friction (module docstring).
    """
    opts = options or HydroOptions()
    q, dq = ca.SX.sym("q", dyn.n_q), ca.SX.sym("dq", dyn.n_q)
    t = _terms(model, dyn, opts, q, dq)
    Q = t["Q_te"] + t["Q_drag"] + t["Q_friction"]
    return ca.Function("hydro_forces", [q, dq], [Q], ["q", "dq"], ["Q"])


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
