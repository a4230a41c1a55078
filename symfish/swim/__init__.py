"""Free swimming: compiled simulation, heading control, metrics, point-to-point and ORE studies.

Pipeline: :func:`~symfish.swim.fish.build_fish` (model + wave family → a
:class:`~symfish.swim.spec.SwimSpec`, what to swim, composed by
:func:`~symfish.swim.compose.compose_swim` into a :class:`~symfish.swim.swimmer.SwimSystem`,
the ODE with :mod:`symfish.water.hydro` forces) → :func:`~symfish.swim.simulate.simulate`
(compiled RK4 + ``mapaccum`` at a step chosen from the model,
:mod:`~symfish.swim.step`; CVODES for a stiff fish) → :mod:`~symfish.swim.metrics`. The studies
:func:`run_swim`, :func:`run_p2p` and :func:`run_sweep` return result objects
and write CSV files and figures into a folder.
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
        "symfish.swim.ore": ("ORESweep", "SweepSpec", "run_sweep"),
        "symfish.swim.options": ("p2p_families",),
        "symfish.swim.p2p": ("P2PRow", "P2PStudy", "format_table", "run_p2p"),
        "symfish.swim.report": ("SwimMetrics", "SwimReport", "run_swim"),
        "symfish.swim.integrator": ("build_integrator",),
        "symfish.swim.result": ("SwimResult",),
        "symfish.swim.simulate": ("simulate", "simulate_batch"),
        "symfish.swim.compose": ("compose_swim",),
        "symfish.swim.servo": ("ServoModel",),
        "symfish.swim.spec": ("SwimSpec",),
        "symfish.swim.swimmer": ("SwimSystem",),
        "symfish.swim.system": ("build_swim",),
    },
)
