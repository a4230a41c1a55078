"""The free-swimming fish as an ODE ``ẋ = f(x, p)``: the swim's public face.

A swim is described by a :class:`~symfish.swim.spec.SwimSpec` and built by
:func:`~symfish.swim.compose.compose_swim` into a
:class:`~symfish.swim.swimmer.SwimSystem`. Two joint drives:

* ``"prescribed"``: the joints follow the gait exactly; the base (free, no
  actuator) obeys the base rows of eq 3,
  ``D_bb q̈_b = Q_b − D_bj q̈_j − bias_b`` (``Q`` = :mod:`symfish.water.hydro`), and
  the joint torques follow from the joint rows,
  ``τ = D_jb q̈_b + D_jj q̈_j + bias_j − Q_j``;
* ``"torque"``: every joint is driven by a position-controlled DC servo
  (:class:`~symfish.swim.servo.ServoModel`) tracking the gait, its torque saturated by the
  torque–speed envelope; all of eq 3 is integrated, ``D q̈ = Q + (0, τ) − bias``.

The base may be planar ``(x, y, ψ)`` or 6-DOF ``(x, y, z, ψ, θ, φ)`` (Z-Y-X
Euler angles, :mod:`symfish.swim.level_frame`), the model's derived dynamics
carrying hydrostatics. The outputs per sample are :mod:`symfish.swim.outputs`'.
:func:`build_swim` is the former keyword form of the same build.
"""

from __future__ import annotations

import casadi as ca

from symfish.compile.functionset import Dynamics
from symfish.model.fish import FishModel
from symfish.swim.compose import compose_swim
from symfish.swim.control import HeadingController
from symfish.swim.ldl import ldl_factor as ldl_factor
from symfish.swim.ldl import ldl_solve as ldl_solve
from symfish.swim.ldl import spd_solve as spd_solve
from symfish.swim.options import MODES as MODES
from symfish.swim.outputs import fish_com as fish_com
from symfish.swim.outputs import position_rows as position_rows
from symfish.swim.servo import ServoModel
from symfish.swim.spec import SwimSpec
from symfish.swim.swimmer import SwimSystem

#: what this module defines; the names it had before the parts moved out (``ServoModel``,
#: ``SwimSystem``, ``fish_com``, ``position_rows``, ``MODES``, the LDLᵀ solves) are still importable from it
__all__ = ["build_swim"]


def build_swim(
    model: FishModel,
    dyn: Dynamics,
    motion: ca.Function,
    *,
    mode: str = "prescribed",
    hydro: ca.Function | None = None,
    servo: ServoModel | None = None,
    controller: HeadingController | None = None,
    family: str = "",
    ramp_s: float = 0.0,
    frequency_index: int | None = None,
    coefficients: bool = False,
    lean: bool = False,
) -> SwimSystem:
    """``compose_swim(SwimSpec(model, dyn, motion, ...))``: the swimmer of these fields
    (:class:`~symfish.swim.spec.SwimSpec` says what each means and which combinations it refuses)."""
    spec = SwimSpec(
        model,
        dyn,
        motion,
        mode=mode,
        hydro=hydro,
        servo=servo,
        controller=controller,
        coefficients=coefficients,
        lean=lean,
        family=family,
        ramp_s=ramp_s,
        frequency_index=frequency_index,
    )
    return compose_swim(spec)
