"""Hydrodynamic coefficients as runtime inputs of a swim: ``D``, ``bias`` and ``Q`` of ``c``.

``c`` = the model's coefficient records' values
(:func:`symfish.water.records.coefficient_names`; with no optional term
``(added_mass, drag, friction, trailing_edge)``). The wrench terms' coefficients
are inputs of :func:`symfish.water.hydro.build_hydro`. The added
mass also lives in the derived dynamics, where it enters linearly (each
link's ``m_a ∝ Cm``), so with the model file's value ``Cm0``::

    D(q; Cm)       = D(q) + (Cm − Cm0) · (D₁(q) − D₀(q))
    bias(q, q̇; Cm) = bias(q, q̇) + (Cm − Cm0) · (bias₁ − bias₀)

``D``/``bias`` the model's own compiled dynamics, ``D₁``/``D₀`` those of the
model with ``Cm = 1`` and ``Cm = 0`` (buoyancy cancels in the difference). At
the file's value the correction is exactly zero, so the default vector gives
the model's own dynamics bit for bit; :func:`default_coefficients` is it.
:meth:`CoefficientLoads.base_rows` is the lean form a prescribed swim needs
(the base block of ``D`` and one Newton–Euler pass per dynamics, as
``X₀ + Cm (X₁ − X₀)``: two dynamics instead of three, equal to the form above
to rounding, not bit for bit).
"""

from __future__ import annotations

import dataclasses

import casadi as ca

from symfish.compile import Dynamics
from symfish.compile.build import build_dynamics
from symfish.model import FishModel
from symfish.water.hydro import COEFFICIENT_NAMES, build_hydro
from symfish.water.records import coefficient_names, default_coefficients

__all__ = ["COEFFICIENT_NAMES", "coefficient_names", "default_coefficients", "CoefficientLoads", "coefficient_loads"]


@dataclasses.dataclass(frozen=True)
class CoefficientLoads:
    """``D``, ``bias`` and hydrodynamic ``Q`` of a model as functions of the runtime coefficients."""

    dyn: Dynamics
    unit: Dynamics
    zero: Dynamics
    hydro: ca.Function
    cm0: float

    def _blend(self, name: str, c: ca.SX, *args: ca.SX) -> tuple[ca.SX, ca.SX | tuple]:
        """Function ``name`` of the model's dynamics at Cm = c[0], its first output
        ``X + (Cm − Cm0)(X₁ − X₀)``; and the model's own outputs as they are."""
        x, x1, x0 = (getattr(d, name)(*args) for d in (self.dyn, self.unit, self.zero))
        first = (lambda v: v[0]) if isinstance(x, tuple | list) else (lambda v: v)
        return first(x) + (c[0] - self.cm0) * (first(x1) - first(x0)), x

    def __call__(self, q: ca.SX, dq: ca.SX, c: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(D, bias, Q) at (q, q̇) for coefficients c (module docstring)."""
        return self.mass_matrix(q, c), self._blend("bias", c, q, dq)[0], self.hydro(q, dq, c)

    def inverse_dynamics(self, q: ca.SX, dq: ca.SX, ddq: ca.SX, c: ca.SX) -> ca.SX:
        """``D(q; Cm) q̈ + bias(q, q̇; Cm)`` by the recursive Newton–Euler functions (linear in Cm too)."""
        return self._blend("inverse_dynamics", c, q, dq, ddq)[0]

    def body_dynamics(self, qj: ca.SX, u: ca.SX, du: ca.SX, up: ca.SX, w: ca.SX, c: ca.SX) -> tuple[ca.SX, ca.SX]:
        """The head-frame RNEA ``inverse_dynamics_body`` of a 6-DOF model (tau, twists), linear in Cm
        likewise (the external wrenches ``w`` cancel in the difference; the twists do not depend on Cm)."""
        tau, own = self._blend("inverse_dynamics_body", c, qj, u, du, up, w)
        return tau, own[1]

    def mass_matrix(self, q: ca.SX, c: ca.SX) -> ca.SX:
        """D(q; Cm) alone."""
        return self._blend("mass_matrix", c, q)[0]

    def base_rows(self, q: ca.SX, dq: ca.SX, ddq_j: ca.SX, c: ca.SX, nb: int) -> tuple[ca.SX, ca.SX]:
        """``(D_bb, D_bj q̈_j + bias)`` at Cm = c[0]: the base block of D and the Newton–Euler
        inverse dynamics at ``q̈ = (0, q̈_j)`` (all rows), each as ``X₀ + Cm (X₁ − X₀)``."""
        acc = ca.vertcat(ca.SX.zeros(nb), ddq_j)
        D0, D1 = self.zero.mass_matrix(q)[:nb, :nb], self.unit.mass_matrix(q)[:nb, :nb]
        r0, r1 = self.zero.inverse_dynamics(q, dq, acc), self.unit.inverse_dynamics(q, dq, acc)
        return D0 + c[0] * (D1 - D0), r0 + c[0] * (r1 - r0)


def _with_cm(model: FishModel, cm: float) -> FishModel:
    water = dataclasses.replace(model.water, added_mass_coefficient=cm)
    return dataclasses.replace(model, water=water, sha256=f"{model.sha256}:Cm={cm}")


def coefficient_loads(model: FishModel, dyn: Dynamics, hydro: ca.Function | None = None) -> CoefficientLoads:
    """The coefficient-dependent loads of ``model`` (``hydro`` must take ``(q, dq, c)``)."""
    hydro = hydro if hydro is not None else build_hydro(model, dyn, coefficients=True)
    return CoefficientLoads(
        dyn,
        build_dynamics(_with_cm(model, 1.0)),
        build_dynamics(_with_cm(model, 0.0)),
        hydro,
        model.water.added_mass_coefficient,
    )
