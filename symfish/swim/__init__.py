"""Free swimming, the engine: the swimmer's ODE, its compiled simulation, heading control, metrics.

Pipeline: :func:`~symfish.swim.fish.build_fish` (model + wave family → a
:class:`~symfish.swim.spec.SwimSpec`, what to swim, composed by
:func:`~symfish.swim.compose.compose_swim` into a :class:`~symfish.swim.swimmer.SwimSystem`,
the ODE with :mod:`symfish.water.hydro` forces) → :func:`~symfish.swim.simulate.simulate`
(compiled RK4 + ``mapaccum`` at a step chosen from the model,
:mod:`~symfish.swim.step_choice`; CVODES for a stiff fish) → :mod:`~symfish.swim.metrics`.
The studies built on it (one swim, point to point, operating-region maps) are
:mod:`symfish.studies`; their names are still exported here until symfish 0.3,
with a warning on first use.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "Fish",
    "SwimWave",
    "HeadingController",
    "ORESweep",
    "P2PRow",
    "P2PStudy",
    "ServoModel",
    "SweepSpec",
    "SwimMetrics",
    "SwimReport",
    "SwimResult",
    "SwimSpec",
    "SwimSystem",
    "build_fish",
    "build_integrator",
    "build_swim",
    "compose_swim",
    "format_table",
    "wave_params",
    "p2p_families",
    "run_p2p",
    "run_sweep",
    "run_swim",
    "simulate",
    "simulate_batch",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.swim.control": ("HeadingController",),
        "symfish.swim.fish": ("Fish", "SwimWave", "build_fish", "wave_params"),
        "symfish.studies.ore": ("ORESweep", "SweepSpec", "run_sweep"),
        "symfish.swim.options": ("p2p_families",),
        "symfish.studies.p2p": ("P2PRow", "P2PStudy", "format_table", "run_p2p"),
        "symfish.studies.free_swim": ("SwimMetrics", "SwimReport", "run_swim"),
        "symfish.swim.integrator": ("build_integrator",),
        "symfish.swim.result": ("SwimResult",),
        "symfish.swim.simulate": ("simulate", "simulate_batch"),
        "symfish.swim.compose": ("compose_swim",),
        "symfish.swim.servo": ("ServoModel",),
        "symfish.swim.spec": ("SwimSpec",),
        "symfish.swim.swimmer": ("SwimSystem",),
        "symfish.swim.system": ("build_swim",),
    },
    moved={
        name: "symfish.studies"
        for name in ("ORESweep", "SweepSpec", "run_sweep", "P2PRow", "P2PStudy", "format_table", "run_p2p")
        + ("SwimMetrics", "SwimReport", "run_swim")
    },
)
