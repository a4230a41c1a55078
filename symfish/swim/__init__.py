"""Free swimming: compiled simulation, heading control, metrics, point-to-point and ORE studies.

Pipeline: :func:`~symfish.swim.fish.build_fish` (model + wave family → a
:class:`~symfish.swim.system.SwimSystem`, the ODE with
:mod:`symfish.hydro` forces) → :func:`~symfish.swim.simulate.simulate`
(compiled RK4 + ``mapaccum`` at a step chosen from the model,
:mod:`~symfish.swim.step`; CVODES for a stiff fish) → :mod:`~symfish.swim.metrics`. The studies
:func:`run_swim`, :func:`run_p2p` and :func:`run_sweep` return result objects
and write CSV files and figures into a folder.
"""

from symfish.swim.control import HeadingController
from symfish.swim.fish import Fish, SwimWave, build_fish, wave_params
from symfish.swim.ore import ORESweep, SweepSpec, run_sweep
from symfish.swim.p2p import P2PRow, P2PStudy, format_table, run_p2p
from symfish.swim.report import SwimMetrics, SwimReport, run_swim
from symfish.swim.simulate import SwimResult, build_integrator, simulate, simulate_batch
from symfish.swim.system import ServoModel, SwimSystem, build_swim

__all__ = [
    "Fish", "SwimWave", "HeadingController", "ORESweep", "P2PRow", "P2PStudy", "ServoModel",
    "SweepSpec", "SwimMetrics", "SwimReport", "SwimResult", "SwimSystem", "build_fish",
    "build_integrator", "build_swim", "format_table", "wave_params", "run_p2p", "run_sweep",
    "run_swim", "simulate", "simulate_batch",
]
