"""Which families of a point-to-point study swam the very same motion, and why.

At the study's equal tail amplitude some families are one wave under two
names, and their rows agree digit for digit:

- ``nurb-norm-quadratic`` / ``nurb-norm-cubic`` (eq 10-11) divide the
  ``lh-quadratic`` / ``lh-cubic`` envelope by the constant √(c1² + c2² [+ c3²]);
  scaling every family to the same tail amplitude takes that constant out again,
  so with the same coefficients they are the Lighthill waves.
- ``nurbs-quadratic`` and ``nurbs-cubic`` (eq 9) default to control values
  fitted to the same Videler-Hess envelope, a quadratic in x/L that both spline
  spaces (degree 2 and 3) hold exactly: one envelope, two parametrisations.
  Other control values give other waves.

:func:`identical_swims` finds such pairs from the swims themselves (nothing is
assumed), :func:`notes` words them for the table.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from symfish.swim.simulate import SwimResult

__all__ = ["identical_swims", "notes", "WHY", "SAME_TOLERANCE"]

#: two swims are the same motion when every sampled state agrees to this (m, rad); a different
#: wave differs by orders of magnitude more, rounding in the two wave forms by ~1e-16
SAME_TOLERANCE = 1e-9

#: why a family swims another's wave at equal tail amplitude (see the module docstring)
WHY = {
    frozenset(
        {"lh-quadratic", "nurb-norm-quadratic"}
    ): "the normalised envelope is the Lighthill one over a constant, which the equal tail amplitude scales out",
    frozenset(
        {"lh-cubic", "nurb-norm-cubic"}
    ): "the normalised envelope is the Lighthill one over a constant, which the equal tail amplitude scales out",
    frozenset(
        {"nurbs-quadratic", "nurbs-cubic"}
    ): "both default control values give the same Videler-Hess envelope (a quadratic both spline degrees hold exactly)",
}


def identical_swims(swims: Mapping[str, SwimResult]) -> list[tuple[str, str]]:
    """Pairs (earlier, later family) whose sampled states agree to :data:`SAME_TOLERANCE`."""
    names, pairs = list(swims), []
    for j, later in enumerate(names):
        for earlier in names[:j]:
            a, b = swims[earlier], swims[later]
            if a.q.shape == b.q.shape and np.abs(a.q - b.q).max(initial=0.0) <= SAME_TOLERANCE:
                pairs.append((earlier, later))
                break
    return pairs


def notes(swims: Mapping[str, SwimResult]) -> list[str]:
    """One line per family that swam another's motion exactly, with the reason where known."""
    out = []
    for earlier, later in identical_swims(swims):
        why = WHY.get(frozenset({earlier, later}), "their waves coincide at equal tail amplitude")
        out.append(f"note: {later} swam exactly as {earlier}: {why}")
    return out
