"""The 6-DOF free swim: hydrostatics, symmetry, conservation laws and analytic cross-checks.

Every swim here runs CasADi's virtual machine (``compiled=False``: no C
compile in a test) at a fixed 1 ms RK4 step, through the same
``SwimSpec``/``compose_swim``/``simulate`` path as every swim.

* a planar gait on an up-down-symmetric, neutrally buoyant fish on the 6-DOF
  base stays in its plane and reproduces the planar swim (x, y, ψ);
* righting in roll with the centre of buoyancy δ above the centre of mass:
  "dry" (no added mass, no drag — water's density kept, its inertia and
  resistance removed: an idealisation in which the analytic small-angle
  period ``2π √(I/(m g δ))`` holds exactly) the period matches to 1 %; in
  ideal water (added mass, no drag) it matches the added-mass-modified
  period (roll added inertia of the flat section plus the sway of the water
  held at the geometric centre, derived in :func:`_added_mass_period`); with
  drag the roll decays;
* without water or gravity a driven fish's linear and angular momentum are
  conserved (zero momentum: the COM stays put); a passive dry fish keeps its
  energy to 1e-6;
* cross-check against an analytic solution: the steady sinking speed of a
  negatively buoyant rigid body (joint locked) under the quadratic cross-flow
  drag of its width, including the |v| regularisation, to 1e-6;
* a swim that pitches past 85° stops with a SimulationError naming time and state.
"""

from __future__ import annotations

import copy
import math
import tomllib

import casadi as ca
import numpy as np
import pytest

from symfish.compile import compile_dynamics
from symfish.derive import derive_dynamics
from symfish.infra.errors import SimulationError
from symfish.model import bundled_model_path, load_model, parse_model
from symfish.swim.compose import compose_swim
from symfish.swim.motion import chord_joint_motion, ramped, scaled_family
from symfish.swim.servo import ServoModel
from symfish.swim.simulate import rollout, simulate, step_for
from symfish.swim.spec import SwimSpec
from symfish.swim.track import link_track, swim_dataset
from symfish.water.hydro import HydroOptions, build_hydro, default_coefficients
from tests.helpers.fishgen import CALIBRATION

RHO, G = 1000.0, 9.81
RK4 = {"dt_s": 1e-3, "method": "rk4", "compiled": False}


def _zero_hydro(n_q: int) -> ca.Function:
    q, dq = ca.SX.sym("q", n_q), ca.SX.sym("dq", n_q)
    return ca.Function("hydro_forces", [q, dq], [ca.SX.zeros(n_q)], ["q", "dq"], ["Q"])


def _motion(n_joints: int, q: ca.SX | None = None, p: ca.SX | None = None, t: ca.SX | None = None) -> ca.Function:
    """``(t, p) → (q, dq, ddq)``; default: joints locked at 0 (p unused)."""
    t = ca.SX.sym("t") if t is None else t
    p = ca.SX.sym("p", 1) if p is None else p
    q = ca.SX.zeros(n_joints) if q is None else q
    dq = ca.jtimes(q, t, ca.DM(1))
    return ca.Function("joint_motion", [t, p], [q, dq, ca.jtimes(dq, t, ca.DM(1))], ["t", "p"], ["q", "dq", "ddq"])


def _table(
    name: str,
    *,
    section: tuple[float, float],
    drop_m: float,
    volume_fraction: float = 1.0,
    mass_kg: float = 0.25,
    length_m: float = 0.15,
    cm: float = 1.0,
    gravity: float = G,
) -> dict:
    """Two identical links (head on [0, ℓ], tail on [−ℓ, 0] in frame 0) joined by one yaw joint.

    Each link: COM ``drop_m`` below its axis, geometric centre and centre of
    buoyancy on the axis at mid-link, section extents (y, z) = ``section``,
    volume ``volume_fraction · m/ρ``. Fore-aft symmetric about the joint.
    """
    sy, sz = section
    ixx = mass_kg * (sy * sy + sz * sz) / 16.0
    iyy = mass_kg * length_m * length_m / 12.0
    link = {
        "mass_kg": mass_kg,
        "com_m": [length_m / 2, 0.0, -drop_m],
        "inertia_kg_m2": [ixx, iyy, iyy, 0.0, 0.0, 0.0],
        "length_m": length_m,
        "centre_m": [length_m / 2, 0.0, 0.0],
        "buoyancy_centre_m": [length_m / 2, 0.0, 0.0],
        "span_m": sz,
        "width_m": sy,
        "volume_m3": volume_fraction * mass_kg / RHO,
    }
    joint = {
        "name": "yaw",
        "servo": "S",
        "theta_offset_rad": 0.0,
        "d_m": 0.0,
        "a_m": -length_m,
        "alpha_rad": 0.0,
        "angle_min_rad": -0.9,
        "angle_max_rad": 0.9,
        "calibration": dict(CALIBRATION),
    }
    return {
        "model": {"name": name, "base": "6dof"},
        "water": {
            "density_kg_m3": RHO,
            "gravity_m_s2": gravity,
            "added_mass_coefficient": cm,
            "drag_coefficient": 1.5,
            "friction_coefficient": 0.02,
        },
        "servos": {
            "S": {
                "stall_torque_N_m": 1.1,
                "no_load_speed_rad_s": 5.2,
                "voltage_V": 6.0,
                "mass_kg": 0.06,
                "torque_limit_fraction": 0.5,
            }
        },
        "links": [{"name": "head", **link}, {"name": "tail", **copy.deepcopy(link)}],
        "joints": [joint],
    }


# --- (a) a planar gait on the 6-DOF base ---------------------------------------------------------


def _paper_fish_6dof():
    """paper_fish on a 6-DOF base, each link's centre of buoyancy at its COM (no pitching couple)."""
    data = tomllib.loads(bundled_model_path("paper_fish").read_text())
    data["model"] = {**data["model"], "name": "paper_fish_on_6dof", "base": "6dof"}
    for link in data["links"]:
        link["buoyancy_centre_m"] = list(link["com_m"])
    return parse_model(data)


@pytest.mark.parametrize(("mode", "duration"), [("prescribed", 3.0), ("torque", 1.0)])
def test_planar_gait_on_6dof_base_stays_in_plane_and_matches_planar(mode: str, duration: float) -> None:
    planar, spatial = load_model("paper_fish"), _paper_fish_6dof()
    motion = ramped(chord_joint_motion(planar, scaled_family("lh-quadratic")), 0.5)
    gait = [0.002, 0.00835, 2 * np.pi / (0.95 * planar.body_length_m), 1.1, 10.0]
    runs = {}
    for m in (planar, spatial):
        dyn = compile_dynamics(derive_dynamics(m))
        runs[m.base] = simulate(compose_swim(SwimSpec(m, dyn, motion, mode=mode)), gait, duration, **RK4)
    p, s = runs["planar"], runs["6dof"]
    assert s.com.shape[1] == 3 and p.com.shape[1] == 2
    assert np.abs(p.com[-1] - p.com[0]).max() > 0.005  # it swims
    assert np.abs(s.q[:, [2, 4, 5]]).max() <= 1e-9  # z, pitch, roll
    assert np.abs(s.com[:, 2] - s.com[0, 2]).max() <= 1e-9
    assert np.abs(s.q[:, [0, 1, 3]] - p.q[:, :3]).max() <= 1e-9  # x, y, yaw
    assert np.abs(s.q[:, 6:] - p.q[:, 3:]).max() <= 1e-9
    assert np.abs(s.xy - p.xy).max() <= 1e-9
    assert np.abs(s.heading - p.heading).max() <= 1e-9


# --- (b) righting in roll -------------------------------------------------------------------------


def _roll_period(t: np.ndarray, phi: np.ndarray) -> tuple[float, np.ndarray]:
    """Mean period (s) from the downward and upward zero crossings, and the peak |φ| per half period."""
    s = np.sign(phi)
    i = np.flatnonzero(s[1:] * s[:-1] < 0)
    crossings = t[i] - phi[i] * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i])
    peaks = np.array([np.abs(phi[a:b]).max() for a, b in zip(i[:-1], i[1:], strict=True)])
    return 2.0 * float(np.mean(np.diff(crossings))), peaks


def _righting_swim(table: dict, hydro: str, duration: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    model = parse_model(table)
    dyn = compile_dynamics(derive_dynamics(model))
    Q = {"none": _zero_hydro(dyn.n_q), "full": build_hydro(model, dyn)}[hydro]
    system = compose_swim(SwimSpec(model, dyn, _motion(1), hydro=Q))
    r = simulate(system, [0.0], duration, pose=(0, 0, 0, 0, 0, 0.05), output_dt_s=1e-3, **RK4)
    return r.t, r.q[:, 5]


DROP, SECTION, LINK_MASS, LENGTH = 0.01, (0.02, 0.08), 0.25, 0.15


def _added_mass_period(cm: float) -> float:
    """Small-angle roll period (s) of :func:`_table`'s fish, with ``cm`` scaling the water's inertia.

    Water at each geometric centre, δ above the COM: added mass m_y for sway,
    roll added inertia I_ax of the elliptic section. Rolling at φ̇ moves the
    centres sideways at ẏ + δ φ̇; the free sway keeps zero lateral momentum,
    ``m ẏ + m_y (ẏ + δ φ̇) = 0``, so the kinetic energy is ``½ I_eff φ̇²``
    with ``I_eff = I + I_ax + m m_y δ² / (m + m_y)``; restoring couple
    ``m g δ φ`` (neutral buoyancy, buoyancy at the centres).
    """
    sy, sz = SECTION
    m, ell = 2 * LINK_MASS, LENGTH
    I = 2 * LINK_MASS * (sy * sy + sz * sz) / 16.0  # noqa: E741
    m_y = cm * 2 * 0.25 * math.pi * RHO * sz * sz * ell
    a2, b2 = (sy / 2) ** 2, (sz / 2) ** 2
    I_ax = cm * 2 * math.pi * RHO * (a2 - b2) ** 2 / 8.0 * ell
    I_eff = I + I_ax + m * m_y * DROP**2 / (m + m_y)
    return 2 * math.pi * math.sqrt(I_eff / (m * G * DROP))


def test_righting_dry_period_is_the_small_angle_pendulum() -> None:
    """No added mass and no hydrodynamic load; buoyancy kept: T = 2π √(I/(m g δ))."""
    t, phi = _righting_swim(_table("dry_roll", section=SECTION, drop_m=DROP, cm=0.0), "none")
    period, peaks = _roll_period(t, phi)
    expected = _added_mass_period(0.0)
    assert expected == pytest.approx(
        2 * math.pi * math.sqrt(2 * LINK_MASS * (SECTION[0] ** 2 + SECTION[1] ** 2) / 16.0 / (2 * LINK_MASS * G * DROP))
    )
    assert len(peaks) >= 6
    assert period == pytest.approx(expected, rel=0.01)
    assert peaks.min() >= 0.999 * 0.05  # undamped: no water


def test_righting_in_ideal_water_has_the_added_mass_period() -> None:
    """Added mass and roll added inertia of a flat section, no drag: the analytic I_eff period."""
    t, phi = _righting_swim(_table("ideal_roll", section=SECTION, drop_m=DROP), "none", 3.0)
    period, _ = _roll_period(t, phi)
    assert _added_mass_period(1.0) > 1.5 * _added_mass_period(0.0)  # the water matters
    assert period == pytest.approx(_added_mass_period(1.0), rel=0.01)


def test_righting_in_water_is_damped() -> None:
    t, phi = _righting_swim(_table("wet_roll", section=SECTION, drop_m=DROP), "full", 3.0)
    _, peaks = _roll_period(t, phi)
    assert phi[0] == pytest.approx(0.05)
    assert len(peaks) >= 3
    assert np.all(np.diff(peaks) < 0)  # every swing smaller than the one before
    assert peaks[-1] < 0.9 * peaks[0]


# --- (c) conservation without water ---------------------------------------------------------------


def _dry_paper_fish_3d(gravity: float):
    data = tomllib.loads(bundled_model_path("paper_fish_3d").read_text())
    data["water"]["gravity_m_s2"] = gravity
    model = parse_model(data)
    return model, compile_dynamics(derive_dynamics(model, water=False))


def _momenta(model, dyn, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World linear momentum (kg·m/s) and angular momentum about the origin (kg·m²/s)."""
    Jv, Jw, _ = (np.asarray(J) for J in dyn.jacobians(q))
    _o, rot, com, _c = (np.asarray(a) for a in dyn.link_poses(q))
    p, L = np.zeros(3), np.zeros(3)
    for i, link in enumerate(model.links):
        v, w = Jv[3 * i : 3 * i + 3] @ dq, Jw[3 * i : 3 * i + 3] @ dq
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia_kg_m2
        R = rot[:, 3 * i : 3 * i + 3]
        I_world = R @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ R.T
        p += link.mass_kg * v
        L += link.mass_kg * np.cross(com[:, i], v) + I_world @ w
    return p, L


def _gait_3d() -> ca.Function:
    """Yaw and pitch joints of paper_fish_3d swinging at 1.3 Hz (rad), parameter: amplitude."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 1)
    w = 2 * math.pi * 1.3
    q = p[0] * ca.vertcat(
        ca.sin(w * t), 0.5 * ca.sin(w * t + 0.7), 1.4 * ca.sin(w * t - 1.1), 0.6 * ca.sin(w * t - 0.4)
    )
    return _motion(4, q, p, t)


@pytest.mark.parametrize("speed", [0.0, 0.3])
def test_driven_dry_fish_conserves_momentum(speed: float) -> None:
    """3-D gait, no water, no gravity: p and L constant; from zero momentum the COM stays fixed."""
    model, dyn = _dry_paper_fish_3d(0.0)
    system = compose_swim(SwimSpec(model, dyn, _gait_3d(), hydro=_zero_hydro(dyn.n_q)))
    p = system.params([0.4])
    x0 = np.asarray(system.functions["probe"](0.0, np.zeros(6), speed, p)).ravel()
    choice = step_for(system, p, 1e-3, 0.01, "rk4", compiled=False)
    Y = np.vstack(list(rollout(system, p, x0, 150, choice, compiled=False)))
    s = system.output_slices
    q, dq, com = Y[:, s["q"]], Y[:, s["dq"]], Y[:, s["com"]]
    assert np.abs(q[:, 6:]).max() > 0.3 and np.abs(q[:, 3:6]).max() > 1e-3  # it moves, and turns
    momenta = [_momenta(model, dyn, a, b) for a, b in zip(q, dq, strict=True)]
    lin, ang = np.array([m[0] for m in momenta]), np.array([m[1] for m in momenta])
    mass = model.total_mass_kg
    assert np.abs(lin - lin[0]).max() <= 1e-9 * max(1.0, mass * speed)
    assert np.abs(ang - ang[0]).max() <= 1e-9
    drift = com - com[0] - np.outer(Y[:, 0] - Y[0, 0], lin[0] / mass)
    assert np.abs(drift).max() <= 1e-9
    if speed == 0.0:
        assert np.abs(lin).max() <= 1e-10 and np.abs(ang).max() <= 1e-10
        assert np.abs(com - com[0]).max() <= 1e-9


def test_passive_dry_fish_keeps_its_energy() -> None:
    """Free joints (zero servo gains, no back-EMF), no water, gravity on: T + P drifts ≤ 1e-6."""
    model, dyn = _dry_paper_fish_3d(G)
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 1)
    start = _motion(4, ca.DM([0.3, -0.2, 0.5, 0.1]) + t * ca.DM([1.5, -1.0, 2.0, 0.8]), p, t)
    servo = ServoModel((1.0,) * 4, (1e300,) * 4, (1.0,) * 4, kp_N_m_rad=0.0, kd_N_m_s_rad=0.0)
    system = compose_swim(SwimSpec(model, dyn, start, mode="torque", hydro=_zero_hydro(dyn.n_q), servo=servo))
    r = simulate(system, [0.0], 1.0, pose=(0, 0, 0, 0.3, 0.2, 0.1), **RK4)
    assert np.abs(r.tau).max() < 1e-250  # passive
    E = np.array([float(sum(dyn.energy(a, b))) for a, b in zip(r.q, r.dq, strict=True)])
    T0 = float(dyn.energy(r.q[0], r.dq[0])[0])
    assert T0 > 1e-3 and np.ptp(r.q[:, 6:], axis=0).min() > 0.1  # the joints swing
    assert np.abs(E - E[0]).max() <= 1e-6 * T0


# --- (d) cross-check: steady sinking under quadratic drag -----------------------------------------


def test_sinking_speed_matches_the_analytic_terminal_velocity() -> None:
    """A rigid (joint locked), negatively buoyant flat body sinks at the analytic terminal speed.

    Weight minus buoyancy ``W = g (m − ρ V)`` balances the cross-flow drag of
    the extent along frame y for motion along z,
    ``½ ρ Cd s_y ℓ v √(v² + ε² s_z/s_y)`` (the model's regularised |v|), so
    ``v² = (−e² + √(e⁴ + 4 K²))/2`` with ``K = W / (½ ρ Cd s_y ℓ)``,
    ``e² = ε² s_z/s_y``. Trailing-edge term off (it would push the body along
    its axis); skin friction acts along the axis only (zero here).
    """
    sy, sz = 0.03, 0.07
    table = _table("sinker", section=(sy, sz), drop_m=0.0, volume_fraction=0.8)
    model = parse_model(table)
    dyn = compile_dynamics(derive_dynamics(model))
    opts = HydroOptions(trailing_edge=False)
    system = compose_swim(SwimSpec(model, dyn, _motion(1), hydro=build_hydro(model, dyn, opts)))
    r = simulate(system, [0.0], 4.0, **RK4)
    W = G * 2 * (LINK_MASS - RHO * 0.8 * LINK_MASS / RHO)
    K = W / (0.5 * RHO * 1.5 * sy * 2 * LENGTH)
    e2 = opts.eps_m_s**2 * sz / sy
    v = math.sqrt((-e2 + math.sqrt(e2 * e2 + 4 * K * K)) / 2)
    assert 0.1 < v < 1.0
    assert -r.dq[-1, 2] == pytest.approx(v, rel=1e-6)
    assert np.abs(r.dq[:, [0, 1, 3, 4, 5]]).max() <= 1e-9  # no drift, no rotation
    assert r.com[-1, 2] < -1.0
    assert r.mean_velocity(3.0)[2] == pytest.approx(-v, rel=1e-5)
    ds = swim_dataset(r, link_track(model, dyn, r), {})  # the labelled swim carries depth and attitude
    assert float(ds["com_z"][-1]) == r.com[-1, 2] and "roll" in ds and "pitch" in ds


# --- the Euler singularity ------------------------------------------------------------------------


def test_pitching_past_85_degrees_is_refused_with_time_and_state() -> None:
    """A fish whose centre of buoyancy is far ahead of its COM turns nose-up past 85°."""
    table = _table("nose_up", section=(0.04, 0.04), drop_m=0.0, cm=0.0)
    table["links"][0]["buoyancy_centre_m"] = [0.15, 0.0, 0.0]  # at the nose
    model = parse_model(table)
    dyn = compile_dynamics(derive_dynamics(model))
    system = compose_swim(SwimSpec(model, dyn, _motion(1), hydro=_zero_hydro(dyn.n_q)))
    with pytest.raises(SimulationError) as err:
        simulate(system, [0.0], 5.0, pose=(0, 0, 0, 0, 0, 0.01), **RK4)
    text = str(err.value)
    assert "singular" in text and "85°" in text and "t = " in text and "q = [" in text
    assert err.value.problems[0].field == "theta_rad"


# --- runtime coefficients on a 6-DOF fish ---------------------------------------------------------


def test_runtime_coefficients_on_a_6dof_fish() -> None:
    """``coefficients=True``: the model file's vector gives the same Q; the swim the same path,
    and a doubled drag coefficient a different one."""
    model = load_model("paper_fish_3d")
    dyn = compile_dynamics(derive_dynamics(model))
    fixed, runtime = build_hydro(model, dyn), build_hydro(model, dyn, coefficients=True)
    c0 = default_coefficients(model)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, dq = rng.uniform(-0.6, 0.6, dyn.n_q), rng.normal(size=dyn.n_q)
        a, b = np.asarray(fixed(q, dq)).ravel(), np.asarray(runtime(q, dq, c0)).ravel()
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 1)
    gait = _motion(4, p[0] * ca.vertcat(ca.sin(7 * t), 0.3 * ca.sin(7 * t), 1.5 * ca.sin(7 * t - 1.2), 0), p, t)
    plain = simulate(compose_swim(SwimSpec(model, dyn, gait)), [0.3], 0.5, **RK4)
    system = compose_swim(SwimSpec(model, dyn, gait, coefficients=True))
    same = simulate(system, [0.3], 0.5, **RK4)
    assert np.abs(same.q - plain.q).max() <= 1e-10
    c = system.params([0.3], coefficients=c0 * np.array([1.0, 2.0, 1.0, 1.0]))
    x0 = np.asarray(system.functions["initial"](np.zeros(6), c)).ravel()
    Y = np.vstack(list(rollout(system, c, x0, 50, step_for(system, c, 1e-3, 0.01, "rk4", False), False)))
    assert np.abs(Y[-1, system.output_slices["q"]] - plain.q[-1]).max() > 1e-6
