"""The compiled dynamics of one model as data: :class:`Dynamics`, its named CasADi Functions
(built by :func:`symfish.compile.functions.compile_dynamics`; the names are
:data:`symfish.compile.functions.FUNCTION_NAMES`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

__all__ = ["Dynamics"]


@dataclass(frozen=True)
class Dynamics:
    """Compiled dynamics of one model: named ``casadi.Function`` objects."""

    model_name: str
    base: str
    names: tuple[str, ...]
    n_joints: int
    functions: dict[str, ca.Function] = field(repr=False)

    @property
    def n_q(self) -> int:
        """Number of generalised coordinates."""
        return len(self.names)

    @property
    def n_base(self) -> int:
        """Number of base coordinates (3 planar, 6 spatial)."""
        return self.n_q - self.n_joints

    def __getattr__(self, name: str) -> ca.Function:
        functions = self.__dict__.get("functions", {})
        if name in functions:
            return functions[name]
        raise AttributeError(name)

    def instructions(self) -> dict[str, int]:
        """CasADi instruction count of every function (a size measure)."""
        return {name: f.n_instructions() for name, f in self.functions.items()}
