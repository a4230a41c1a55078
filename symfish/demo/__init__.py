"""The demo: the whole pipeline on one fish, as a library job (``symfish demo`` prints it).

:func:`run_demo` runs the stages of :mod:`~symfish.demo.pipeline` (dynamics, gait
and tables, point to point, operating region, optimisation, calibration, a 3-D
manoeuvre) with :class:`DemoOptions`, reporting through a :class:`DemoIO`
(:class:`PlainIO` for a notebook; the command line passes its rich one).
"""

from symfish.infra.lazy import lazy_exports

__all__ = ["DemoOptions", "DemoIO", "PlainIO", "DemoReport", "StageOutcome", "run_demo", "STAGES"]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.demo.io": ("DemoOptions", "DemoIO", "PlainIO"),
        "symfish.demo.pipeline": ("DemoReport", "StageOutcome", "run_demo", "STAGES"),
    },
)
