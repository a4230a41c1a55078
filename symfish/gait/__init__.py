"""Body wave → joint trajectories → torques → servo check (SPEC §5).

The usual path::

    from symfish.model.read import load_model
    from symfish.waves import make_wave
    from symfish.gait import solve_gait, gait_torques, check_servos

    model = load_model("paper_fish")
    wave = make_wave("lh-cubic", L=model.body_length_m, k=2 * 3.14159 / 0.45, f=1.1)
    gait = solve_gait(model, wave, rate_hz=1000.0)        # QP IK with joint limits
    torques = gait_torques(model, gait, forward_speed_m_s=0.15)
    print(check_servos(model, gait, torques).report())

The head is the reference frame: it is held on the body axis while the
joints bend the chain onto the midline (:mod:`symfish.gait.chain`).
:func:`build_joint_motion` gives the same fit as a differentiable CasADi
Function for the optimiser and the simulator.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "BACKENDS",
    "CheckedGait",
    "GaitOptions",
    "checked_gait",
    "DEFAULT_NEWTON_STEPS",
    "ENVELOPES",
    "HEADS",
    "METHODS",
    "QPIK",
    "Gait",
    "IKOptions",
    "JointCheck",
    "PlanarChain",
    "ServoCheck",
    "Torques",
    "build_joint_motion",
    "build_qp_ik",
    "chain_points",
    "check_servos",
    "difference_derivatives",
    "evaluate_motion",
    "fit_closed_form",
    "gait_from_angles",
    "gait_torques",
    "head_pose",
    "is_periodic",
    "midline_residual",
    "planar_chain",
    "prescribed_states",
    "sample_times",
    "solve_gait",
    "spline_derivatives",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.gait.chain": ("HEADS", "PlanarChain", "chain_points", "planar_chain"),
        "symfish.gait.checked": ("CheckedGait", "GaitOptions", "checked_gait"),
        "symfish.gait.fit": ("head_pose", "midline_residual"),
        "symfish.gait.gait": (
            "Gait",
            "difference_derivatives",
            "gait_from_angles",
            "sample_times",
            "spline_derivatives",
        ),
        "symfish.gait.generate": ("METHODS", "is_periodic", "solve_gait"),
        "symfish.gait.ik": ("BACKENDS", "QPIK", "IKOptions", "build_qp_ik", "fit_closed_form"),
        "symfish.gait.motion": ("DEFAULT_NEWTON_STEPS", "build_joint_motion", "evaluate_motion"),
        "symfish.gait.servo": ("ENVELOPES", "JointCheck", "ServoCheck", "check_servos"),
        "symfish.gait.torques": ("Torques", "gait_torques", "prescribed_states"),
    },
)
