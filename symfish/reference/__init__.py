"""Independent implementations symfish is checked against in tests and benchmarks (optional extras).

- :mod:`~symfish.reference.pinocchio` — the rigid chain in Pinocchio (PyPI ``pin``), from
  symfish's URDF or joint by joint;
- :mod:`~symfish.reference.mujoco` — the same fish and joint motion in MuJoCo (the swim's
  timing and plumbing peer).

Nothing in the pipeline imports this package; ``pip install symfish[test]`` brings the peers.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "VARIANTS",
    "dh_fixed_part",
    "link_inertia_matrix",
    "pinocchio_root",
    "pinocchio_from_urdf",
    "pinocchio_chain",
    "pinocchio_chain_by_hand",
    "rot_x",
    "rot_z",
    "MujocoSwim",
    "fish_mjcf",
    "mujoco_swim",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.reference.pinocchio": (
            "VARIANTS",
            "dh_fixed_part",
            "link_inertia_matrix",
            "pinocchio_root",
            "pinocchio_from_urdf",
            "pinocchio_chain",
            "pinocchio_chain_by_hand",
            "rot_x",
            "rot_z",
        ),
        "symfish.reference.mujoco": ("MujocoSwim", "fish_mjcf", "mujoco_swim"),
    },
)
