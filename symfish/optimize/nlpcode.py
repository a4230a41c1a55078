"""The generated C of an optimisation problem's NLP: which functions, how optimised, which cache entry.

IPOPT calls the objective, the constraints, the objective's gradient (one
reverse sweep), the constraints' Jacobian (forward sweeps, one per decision
variable) and, with ``hessian = "exact"``, the Lagrangian's Hessian.
:func:`nlp_source` generates the oracle and exactly the functions ``nlpsol``
derived from it. The swim kernel (:mod:`symfish.optimize.problem`: one SX
function, right-hand side and node values, ``max_num_dir = 1``) appears once,
with one copy of each of its derivatives, looped over directions and RK4
steps by CasADi's ``mapaccum``; everything else is CasADi's MX glue (copies
and loops around the kernel calls).

Optimisation is chosen per function by measurement (paper_p2p, 2 shared
cores; ``benchmarks/bench_optimize.py``): clang ``-O1`` on the whole 0.8 MB of
C took 82 s of CPU (loop passes over the glue), ``-O0`` 1.8 s but the solve
ran 2.3 × slower; ``-O1`` on the SX kernels only (``#pragma clang optimize
off`` around the glue; ``#pragma GCC optimize`` under gcc) took 6.3 s and
solved as fast as with the glue at ``-O1`` too (2.3–2.5 s of CPU for the
same 79 iterations). The C is two translation units, compiled side by side
(:data:`SEPARATE`) and linked into one library.

:func:`nlp_library` compiles the source into the content-addressed cache of
:mod:`symfish.compile.cache` (clang when installed, else gcc; ``$CC``
overrides), named after the model. The C depends on the model, the wave
family, the objective, the discretisation, the limits' scales and the
decision variables' scales — not on the start, the target or any bound of a
variable or a limit (those are NLP parameters and bounds at run time) — so
a re-solve with a new target or new bounds loads the library it has.
"""

from __future__ import annotations

import re
from pathlib import Path

import casadi as ca

from symfish.compile.cache import build_library
from symfish.optimize.nlp import Problem

__all__ = ["oracle", "nlp_source", "nlp_library", "mark_kernels", "NLP_FLAGS", "NLP_COMPILERS", "KERNEL", "SEPARATE"]

NLP_FLAGS = ("-O1", "-fPIC", "-shared")  #: the kernels' level; the glue is compiled unoptimised
NLP_COMPILERS = ("clang",)  #: tried before gcc; ``$CC`` still wins
KERNEL = "swim_stage"  #: generated functions whose name contains this are optimised
#: functions compiled in a translation unit of their own, beside the rest: the constraints' Jacobian
#: holds the kernel's forward derivative, the largest function (taper5_p2p: 787 kB of C, 17.9 s of
#: clang -O1; the rest 727 kB, 8.9 s; the single 1.35 MB unit 29.2 s)
SEPARATE = ("nlp_jac_g",)

_OFF = (
    "#ifdef __clang__\n#pragma clang optimize off\n#else\n#pragma GCC push_options\n"
    '#pragma GCC optimize ("O0")\n#endif\n'
)
_ON = "#ifdef __clang__\n#pragma clang optimize on\n#else\n#pragma GCC pop_options\n#endif\n"
_FUNCTION = re.compile(r"\n(?=/\* (\w+):\()")  # CasADi writes "/* name:(inputs)->(outputs) */" first


def oracle(problem: Problem) -> ca.Function:
    """The NLP ``(x, p) → (f, g)`` of ``problem`` as the Function ``nlp`` (``nlpsol``'s oracle)."""
    nlp = problem.nlp
    return ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]], ["x", "p"], ["f", "g"])


def mark_kernels(source: str, kernel: str = KERNEL) -> str:
    """``source`` with every generated function except those named ``*kernel*`` compiled unoptimised."""
    parts = _FUNCTION.split(source)
    out, optimised = [parts[0]], True  # the preamble's small helpers stay optimised
    for name, body in zip(parts[1::2], parts[2::2], strict=True):
        want = kernel in name
        if want != optimised:
            out.append(_ON if want else _OFF)
            optimised = want
        out.append(body)
    if not optimised:
        out.append(_ON)
    return "\n".join(out)


def nlp_source(solver: ca.Function, nlp: ca.Function) -> tuple[str, ...]:
    """C of the oracle and of every function the ``nlpsol`` ``solver`` of ``nlp`` derived from it:
    translation units built side by side, the oracle with the rest first, then
    :data:`SEPARATE`'s functions (when the solver has them); each unit holds its own copy
    of the kernels it calls."""
    names = list(solver.get_function())
    separate = [n for n in names if n in SEPARATE]
    groups = [[n for n in names if n not in SEPARATE]] + ([separate] if separate else [])
    units = []
    for i, group in enumerate(groups):
        cg = ca.CodeGenerator(f"symfish_nlp_{i}.c", {"with_header": False, "verbose": False})
        if i == 0:
            cg.add(nlp)
        for name in group:
            cg.add(solver.get_function(name))
        units.append(mark_kernels(cg.dump()))
    return tuple(units)


def nlp_library(problem: Problem, solver: ca.Function, nlp: ca.Function) -> Path:
    """The compiled library of ``problem``'s NLP (built once per distinct source)."""
    return build_library(nlp_source(solver, nlp), f"nlp_{problem.scenario.model.name}", NLP_FLAGS, NLP_COMPILERS)
