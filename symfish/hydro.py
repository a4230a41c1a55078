"""Hydrodynamic generalised forces on the swimming chain (SPEC §9).

What is modelled, and what is not (so nothing is counted twice)
----------------------------------------------------------------
Each link's section has two extents, ``(s_y, s_z) = Link.section_m`` along
its frame's y and z axes (``span_m`` is ``s_z``; a round section has
``s_y = s_z``, the planar models' case). The compiled dynamics
(:mod:`symfish.compile.functions`) already carry the *ideal-fluid reactive*
load: each link's entrained water at its geometric centre — added mass
``m_y = Cm · ¼ π ρ s_z² · ℓ`` for motion along y, ``m_z = Cm · ¼ π ρ s_y² · ℓ``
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
     (force ∝ U^1.5; :mod:`symfish.skin_friction`);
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

Runtime coefficients: with ``coefficients=True`` the Function takes a third
input ``c`` = (``added_mass``, ``drag``, ``friction``, ``trailing_edge``) —
Cm (in the trailing-edge mass), Cd, Cf and a dimensionless scale of the
trailing-edge force (1 = Lighthill's) — instead of the model file's values,
so one compiled swim serves every value; :func:`default_coefficients` is the
model file's vector. (Cm also scales the added mass inside ``D`` and ``C``:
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

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.special import ellipe

from symfish.compile.functions import Dynamics
from symfish.errors import BadValue, SimulationError
from symfish.model import FishModel, Link
from symfish.skin_friction import friction_speed

__all__ = ["HydroOptions", "build_hydro", "build_hydro_terms", "build_link_water", "trailing_edge_mass",
           "trailing_edge_masses", "perimeter_m",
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


def trailing_edge_masses(model: FishModel) -> tuple[float, float]:
    """Added mass per unit length of the caudal fin's section for motion along its frame's y and z
    (kg/m): ``Cm · ¼ π ρ s_z²`` and ``Cm · ¼ π ρ s_y²`` (``(s_y, s_z) = Link.section_m``), times the
    file's ``trailing_edge_scale`` (default 1)."""
    w = model.water
    k = w.added_mass_coefficient * 0.25 * math.pi * w.density_kg_m3
    sy, sz = model.links[-1].section_m
    m = (k * sz ** 2, k * sy ** 2)
    return m if w.trailing_edge_scale == 1.0 else (m[0] * w.trailing_edge_scale, m[1] * w.trailing_edge_scale)


def trailing_edge_mass(model: FishModel) -> float:
    """Added mass per unit length at the caudal fin for motion along its frame's y, ``Cm · ¼ π ρ s_tail²``
    (kg/m), times the file's ``trailing_edge_scale`` (default 1) — the mass the in-plane trailing-edge
    force uses (:func:`trailing_edge_masses` gives both directions)."""
    return trailing_edge_masses(model)[0]


def perimeter_m(section: tuple[float, float]) -> float:
    """Perimeter (m) of an elliptic section of extents ``(s_y, s_z)``: ``π s`` when round, else
    ``4 a E(1 − b²/a²)`` (a ≥ b the half-extents, E the complete elliptic integral of the second kind)."""
    sy, sz = section
    if sy == sz:
        return math.pi * sz
    a, b = max(sy, sz) / 2, min(sy, sz) / 2
    return float(4 * a * ellipe(1 - (b / a) ** 2))


def _normal_drag(link: Link, vn: ca.SX, axes: tuple[ca.SX, ca.SX], k: float | ca.SX, eps2: float) -> ca.SX:
    """Quadratic cross-flow drag per unit length (N/m) on normal velocity vn; ``k = ½ ρ Cd``.

    Round section: ``−k s |v_n| v_n``. Elliptic section, extents ``(s_y, s_z)``
    along the frame's y and z: the drag of the extent projected normal to
    ``v_n``, ``−k √(s_z² v_y² + s_y² v_z²) v_n`` (``v_y``, ``v_z`` the
    components on the frame's y and z axes): moving along y it meets the
    extent along z and vice versa, and it reduces to the round form when
    ``s_y = s_z``. ``|·|`` regularised by ``ε² s_y s_z``.
    """
    sy, sz = link.section_m
    if sy == sz:
        return -k * sz * ca.sqrt(ca.dot(vn, vn) + eps2) * vn
    vy, vz = ca.dot(vn, axes[0]), ca.dot(vn, axes[1])
    return -k * ca.sqrt(sz * sz * vy * vy + sy * sy * vz * vz + eps2 * sy * sz) * vn


def _link_loads(model: FishModel, opts: HydroOptions, i: int, vc: ca.SX, dtau: ca.SX,
                frame: tuple[ca.SX, ca.SX, ca.SX], cd: float | ca.SX, cf: float | ca.SX) -> tuple[ca.SX, ca.SX]:
    """Resultant ``Σ f ds`` (N) and first moment ``Σ s f ds`` (N·m) of link i's resistive load.

    A station at ``s`` along the axis moves at ``v = v_c + s τ̇``; the
    generalised force of the load is ``J_cᵀ Σ f ds + J_τᵀ Σ s f ds``.
    """
    link, water = model.links[i], model.water
    rho, eps2 = water.density_kg_m3, opts.eps_m_s ** 2
    tau = frame[0]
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
            f += _normal_drag(link, vn, frame[1:], 0.5 * rho * cd, eps2)
        if opts.friction:
            f += -0.5 * rho * cf * perimeter_m(link.section_m) * friction_speed(model, i, u, eps2) * u * tau
        F += f * ds
        M += f * (s * ds)
    return F, M


def _terms(model: FishModel, dyn: Dynamics, opts: HydroOptions,
           q: ca.SX, dq: ca.SX, c: ca.SX | None = None, fused: bool = False) -> dict[str, ca.SX]:
    """Generalised forces of each term (nq each) and the world trailing-edge force.

    ``c``: runtime coefficients (:data:`COEFFICIENT_NAMES`), None for the model file's.
    ``fused``: only their sum ``Q``, by one reverse sweep through the link geometry
    (the trailing-edge force at ``tip = c − (ℓ/2) τ`` enters as ``F`` on ``c`` and
    ``−(ℓ/2) F`` on ``τ``); otherwise one sweep per term.
    """
    if not 1 <= opts.gauss_points <= 5:
        raise SimulationError("invalid hydrodynamic options",
                              [BadValue("gauss_points", opts.gauss_points, "integer in 1..5")])
    _origin, rot, _com, centre = dyn.link_poses(q)
    n = len(model.links) - 1
    taus = [rot[:, 3 * i] for i in range(n + 1)]  # link axes (frame x), headward
    frames = [(rot[:, 3 * i], rot[:, 3 * i + 1], rot[:, 3 * i + 2]) for i in range(n + 1)]
    flat = [i for i, link in enumerate(model.links) if link.section_m[0] != link.section_m[1]]
    geometry = ca.vertcat(*[ca.vertcat(centre[:, i], taus[i]) for i in range(n + 1)],
                          *[frames[i][1] for i in flat])  # then e_y of each non-round link (roll)
    rates = ca.jtimes(geometry, q, dq)  # (v_c, τ̇) of every link, then ė_y
    w = model.water
    cd, cf = (w.drag_coefficient, w.friction_coefficient) if c is None else (c[1], c[2])
    loads = {"Q_drag": [], "Q_friction": []}
    for key, on in (("Q_drag", opts.drag), ("Q_friction", opts.friction)):
        one = HydroOptions(False, key == "Q_drag", key == "Q_friction",
                           opts.gauss_points, opts.eps_m_s)
        for i in range(n + 1):
            vc, dtau = rates[6 * i:6 * i + 3], rates[6 * i + 3:6 * i + 6]
            F, M = _link_loads(model, one, i, vc, dtau, frames[i], cd, cf) if on else (ca.SX.zeros(3),) * 2
            loads[key] += [F, M]
    roll = _roll_drag(model, flat, rates[6 * (n + 1):], frames, 0.25 * w.density_kg_m3 * cd, opts.eps_m_s)
    loads["Q_drag"] += roll if opts.drag else [ca.SX.zeros(3)] * len(flat)
    loads["Q_friction"] += [ca.SX.zeros(3)] * len(flat)
    # trailing edge: tip = centre − (ℓ/2) τ of the last link
    half = model.links[n].length_m / 2.0
    tau = taus[n]
    F_te = _trailing_edge(model, rates[6 * n:6 * n + 3] - half * rates[6 * n + 3:6 * n + 6], frames[n], c)
    if not opts.trailing_edge:
        F_te = ca.SX.zeros(3)
    if fused:
        total = ca.vertcat(*loads["Q_drag"]) + ca.vertcat(*loads["Q_friction"])
        total[6 * n:6 * n + 3] += F_te
        total[6 * n + 3:6 * n + 6] -= half * F_te
        return {"Q": ca.jtimes(geometry, q, total, True)}
    Q_drag = ca.jtimes(geometry, q, ca.vertcat(*loads["Q_drag"]), True)
    Q_fric = ca.jtimes(geometry, q, ca.vertcat(*loads["Q_friction"]), True)
    tip = centre[:, n] - half * tau
    Q_te = ca.jtimes(tip, q, F_te, True)
    return {"Q_te": Q_te, "Q_drag": Q_drag, "Q_friction": Q_fric, "F_te": F_te}


def _roll_drag(model: FishModel, flat: list[int], dey: ca.SX, frames: list[tuple[ca.SX, ca.SX, ca.SX]],
               k: float | ca.SX, eps: float) -> list[ca.SX]:
    """Loads on ``e_y`` of the non-round links ``flat`` (rates ``dey``) from their roll drag, ``k = ¼ ρ Cd``.

    ``ω_x = ė_y · e_z``, so the moment's (:func:`_roll_moment`) power is
    ``(M_x e_z) · ė_y``: the load on ``e_y`` is ``M_x e_z``.
    """
    return [frames[i][2] * _roll_moment(model.links[i], ca.dot(dey[3 * j:3 * j + 3], frames[i][2]), k, eps)
            for j, i in enumerate(flat)]


def _roll_moment(link: Link, wx: ca.SX, k: float | ca.SX, eps: float) -> ca.SX:
    """Roll-drag moment about the link axis (N·m) at roll rate ``wx`` (rad/s), ``k = ¼ ρ Cd``.

    A section of half-extents a, b rolling at ``ω_x`` meets cross-flow drag on
    its edges: per unit length ``M_x = −¼ ρ Cd (a² − b²)² |ω_x| ω_x`` (a flat
    plate of half-width a: ``2 ∫₀ᵃ ½ ρ Cd (ω r)² r dr``; zero for a round
    section, which pushes no water by turning). ``|ω_x|`` regularised by ``ε / max(a, b)``.
    """
    a, b = link.section_m[0] / 2, link.section_m[1] / 2
    rate = ca.sqrt(wx * wx + (eps / max(a, b)) ** 2)
    return -k * (a * a - b * b) ** 2 * link.length_m * rate * wx


def _trailing_edge(model: FishModel, v: ca.SX, frame: tuple[ca.SX, ca.SX, ca.SX],
                   c: ca.SX | None) -> ca.SX:
    """``F_te = −u M w_n + ½ (w_nᵀ M w_n) τ`` (N), ``M = m_y e_y e_yᵀ + m_z e_z e_zᵀ`` (kg/m).

    ``v`` the tip's velocity (m/s), ``u = v·τ``, ``w_n = v − u τ`` (``frame = (τ, e_y, e_z)``);
    ``m_y``, ``m_z`` the tail section's added masses (:func:`trailing_edge_masses`,
    or from the runtime Cm ``c[0]`` and scale ``c[3]``); round: ``M w_n = m w_n``.
    """
    tau, ey, ez = frame
    u = ca.dot(v, tau)
    wn = v - u * tau
    if c is None:
        my, mz = trailing_edge_masses(model)
    else:
        k = c[0] * c[3] * 0.25 * math.pi * model.water.density_kg_m3
        sy, sz = model.links[-1].section_m
        my, mz = k * sz ** 2, k * sy ** 2
    if model.links[-1].section_m[0] == model.links[-1].section_m[1]:
        return -my * u * wn + 0.5 * my * ca.dot(wn, wn) * tau
    wy, wz = ca.dot(wn, ey), ca.dot(wn, ez)
    Mw = my * wy * ey + mz * wz * ez
    return -u * Mw + 0.5 * (wy * my * wy + wz * mz * wz) * tau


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
    if model.base == "planar":  # one sweep per term: the planar figures' exact summation order
        t = _terms(model, dyn, opts, q, dq, c)
        Q = t["Q_te"] + t["Q_drag"] + t["Q_friction"]
    else:
        Q = _terms(model, dyn, opts, q, dq, c, fused=True)["Q"]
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


def build_link_water(model: FishModel, options: HydroOptions | None = None,
                     coefficients: bool = False) -> ca.Function:
    """"link_water" ``(twists[, c]) → w``: the same loads as :func:`build_hydro`, link by link.

    ``twists`` (6×(n+1), head first): each link's ``(ω, v)`` (rad/s, m/s of its
    frame origin) in its own frame; ``w`` (6×(n+1)): the water's wrench
    ``(n, f)`` on each link about its frame origin, in its frame (N·m, N) —
    resistive loads, roll drag and, on the last link, the trailing-edge force.
    In a link's frame its axes are constants (no rotation matrices, no
    Jacobians): what the 6-DOF swim feeds its head-frame Newton–Euler pass
    (:func:`symfish.compile.rnea.rnea_body_chain`); mapped to generalised
    forces it is ``hydro_forces`` (a test checks the two to rounding).
    """
    opts = options or HydroOptions()
    n = len(model.links)
    nu = ca.SX.sym("twists", 6, n)
    c = ca.SX.sym("c", len(COEFFICIENT_NAMES)) if coefficients else None
    w = model.water
    cd, cf = (w.drag_coefficient, w.friction_coefficient) if c is None else (c[1], c[2])
    axes = (ca.DM([1.0, 0.0, 0.0]), ca.DM([0.0, 1.0, 0.0]), ca.DM([0.0, 0.0, 1.0]))
    columns = []
    for i, link in enumerate(model.links):
        omega, v = nu[:3, i], nu[3:, i]
        r_c = ca.DM(link.centre_m)
        F, M = _link_loads(model, opts, i, v + ca.cross(omega, r_c), ca.cross(omega, axes[0]), axes, cd, cf)
        moment = ca.cross(r_c, F) + ca.cross(axes[0], M)
        if opts.drag and link.section_m[0] != link.section_m[1]:
            moment[0] += _roll_moment(link, omega[0], 0.25 * w.density_kg_m3 * cd, opts.eps_m_s)
        if opts.trailing_edge and i == n - 1:
            r_t = r_c - link.length_m / 2.0 * axes[0]
            F_te = _trailing_edge(model, v + ca.cross(omega, r_t), axes, c)
            F, moment = F + F_te, moment + ca.cross(r_t, F_te)
        columns.append(ca.vertcat(moment, F))
    ins, names = ([nu], ["twists"]) if c is None else ([nu, c], ["twists", "c"])
    return ca.Function("link_water", ins, [ca.horzcat(*columns)], names, ["w"])
