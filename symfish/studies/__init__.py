"""Studies built on the swim engine, each a job that writes its files into a folder.

- one free swim with its metrics (:func:`run_swim`, :mod:`~symfish.studies.free_swim`), its
  figure and animation (:mod:`~symfish.studies.swim_plots`, :mod:`~symfish.studies.animate`);
- the paper's closed-loop point-to-point study, one swim per wave family (:func:`run_p2p`,
  :mod:`~symfish.studies.p2p` with its result types, text table, notes and plots);
- operating-region maps, speed over tail-beat frequency × wavelength (:func:`run_sweep`,
  :mod:`~symfish.studies.ore` with its cells, result and plots).

Every study returns a result object; the CLI prints it, the notebooks plot it.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "SwimMetrics",
    "SwimReport",
    "run_swim",
    "P2PRow",
    "P2PStudy",
    "format_table",
    "run_p2p",
    "ORESweep",
    "SweepSpec",
    "run_sweep",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.studies.free_swim": ("SwimMetrics", "SwimReport", "run_swim"),
        "symfish.studies.p2p": ("P2PRow", "P2PStudy", "format_table", "run_p2p"),
        "symfish.studies.ore": ("ORESweep", "SweepSpec", "run_sweep"),
    },
)
