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

from symfish.compile.build import build_dynamics
from symfish.compile.functionset import Dynamics
from symfish.model.fish import FishModel
from symfish.swim.coefficient_loads import CoefficientLoads
from symfish.water.hydro import COEFFICIENT_NAMES, build_hydro
from symfish.water.records import coefficient_names, default_coefficients

__all__ = ["COEFFICIENT_NAMES", "coefficient_names", "default_coefficients", "coefficient_loads"]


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
