"""The closed-form chain fit as a CasADi Function: wave parameters → joint motion.

:func:`build_joint_motion` writes the recursive fit of :mod:`symfish.gait.ik`
symbolically: walking down the chain from joint 1 (fixed with the head at
``(ℓ_head, 0)`` in the wave frame, see :mod:`symfish.gait.chain`), the next
joint is put on the midline at the segment's length — the intersection of the
circle ``|p − p_i| = ℓ_i`` with the curve ``y = h(x, t)``, found by a fixed
number of Newton steps on ``g(x) = (x − x_i)² + (h(x) − y_i)² − ℓ_i²``
(with ``head="chord"`` the head is the first segment, from the nose)
unrolled in SX, from the chord guess ``x_i + ℓ_i / √(1 + ((h(x_i + ℓ_i) −
y_i)/ℓ_i)²)``. The iterates are not clamped: a clamp that touches an iterate
(the guess is exact whenever ``h(x_i + ℓ_i) = y_i``) would cut the AD
derivatives through it. Segment angles come from the chords, ``φ_i = atan2(Δy, Δx)``, and
``q_i = φ_i − φ_{i−1} − θ0_i``.

The result is smooth in ``t`` and in the wave parameters wherever the wave is,
so the optimiser and the simulator differentiate it by AD: ``dq = ∂q/∂t`` and
``ddq = ∂²q/∂t²`` are forward-mode directional derivatives (``jtimes``), not
finite differences. With the default 8 Newton steps the fit agrees with the
converged numeric fit to ~1e-12 rad for body waves of slope up to ~1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from symfish.gait.chain import PlanarChain, check_head, planar_chain
from symfish.gait.dimension import spatial_fit_needed
from symfish.gait.motion3d import DEFAULT_NEWTON_STEPS_3D, build_spatial_motion
from symfish.infra.caches import Memo
from symfish.infra.errors import BadValue, GaitError
from symfish.model.fish import FishModel
from symfish.waves import Wave, family_key, get_family

__all__ = ["build_joint_motion", "evaluate_motion", "head_pose_expr", "midline_function", "DEFAULT_NEWTON_STEPS"]

DEFAULT_NEWTON_STEPS = 8
_BUILT: Memo[ca.Function] = Memo("joint motions", 32)  #: per (chain, family, L, direction, steps)
#: per (motion, sample count): the mapped Function, kept with its motion (so the id stays its own)
_MAPPED: Memo[tuple[ca.Function, ca.Function]] = Memo("mapped joint motions", 64)


def midline_function(family_name: str, L: float, direction: str) -> tuple[ca.Function, int]:
    """Function "midline" ``(x, t, p) → (h, h_x)`` of a family, and its parameter count."""
    fam = get_family(family_name)
    x, t = ca.SX.sym("x"), ca.SX.sym("t")
    p = ca.SX.sym("p", len(fam.param_names))
    h = fam.expr(x, t, p, L, direction)
    fn = ca.Function("midline", [x, t, p], [h, ca.jacobian(h, x)], ["x", "t", "p"], ["h", "h_x"])
    return fn, len(fam.param_names)


def _intersect(mid: ca.Function, t: Any, p: Any, xi: Any, yi: Any, length: float, steps: int) -> Any:
    """x of the circle–midline intersection tailward of ``(xi, yi)``."""
    h_end = mid(xi + length, t, p)[0]
    x = xi + length / ca.sqrt(1 + ((h_end - yi) / length) ** 2)
    for _ in range(steps):
        h, h_x = mid(x, t, p)
        g = (x - xi) ** 2 + (h - yi) ** 2 - length**2
        dg = 2 * (x - xi) + 2 * (h - yi) * h_x
        x = x - g / dg
    return x


def head_pose_expr(
    mid: ca.Function, t: Any, p: Any, head_length: float, head: str, steps: int = DEFAULT_NEWTON_STEPS
) -> tuple[Any, Any]:
    """Symbolic nose position y0 (m) and head yaw φ0 (rad), see :mod:`symfish.gait.chain`."""
    if head == "axis":
        return ca.SX(0.0), ca.SX(0.0)
    y0 = mid(0.0, t, p)[0]
    x1 = _intersect(mid, t, p, ca.SX(0.0), y0, head_length, steps)
    return y0, ca.atan2(mid(x1, t, p)[0] - y0, x1)


def build_joint_motion(
    model: FishModel,
    wave: Wave | str,
    L: float | None = None,
    direction: str = "tailward",
    head: str = "axis",
    newton_steps: int | None = None,
) -> ca.Function:
    """Named Function "joint_motion" ``(t, p) → (q, dq, ddq)``.

    ``t`` (s) scalar; ``p`` the wave parameters in the family's
    ``param_names`` order (SI); outputs per joint: angle (rad), speed (rad/s),
    acceleration (rad/s²). ``wave`` is a :class:`~symfish.waves.Wave` (its
    family, L and direction are used) or a family name, then ``L`` (m,
    default the model's body length) and ``direction`` apply. ``head``:
    "axis" or "chord" (see :mod:`symfish.gait.chain`). ``newton_steps``:
    unrolled Newton steps per segment (default :data:`DEFAULT_NEWTON_STEPS`;
    per unit, :data:`~symfish.gait.motion3d.DEFAULT_NEWTON_STEPS_3D`, in 3-D).

    A model with pitch joints (or a 3-D family) takes the 3-D chain fit of
    :func:`symfish.gait.motion3d.build_spatial_motion` (head on the axis).
    """
    if isinstance(wave, Wave):
        family, L, direction = wave.family, wave.L, wave.direction
    else:
        family = wave
    L = model.body_length_m if L is None else L
    spatial = spatial_fit_needed(model, family)
    if newton_steps is None:
        newton_steps = DEFAULT_NEWTON_STEPS if spatial is None else DEFAULT_NEWTON_STEPS_3D
    if not isinstance(newton_steps, int) or not 1 <= newton_steps <= 50:
        raise GaitError("invalid Newton step count", [BadValue("newton_steps", newton_steps, "integer in 1..50")])
    check_head(head)
    if spatial is not None:
        if head != "axis":
            raise GaitError(
                "the 3-D chain fit holds the head on the body axis",
                [BadValue("head", head, "'axis' for a 3-D chain or wave")],
            )
        return build_spatial_motion(spatial, family, float(L), direction, newton_steps)
    chain = planar_chain(model)
    key = (chain, family_key(family), float(L), direction, head, newton_steps)
    return _BUILT.get(key, lambda: _build(chain, family, float(L), direction, head, newton_steps))


def _build(chain: PlanarChain, family: str, L: float, direction: str, head: str, newton_steps: int) -> ca.Function:
    mid, n_p = midline_function(family, L, direction)
    t, p = ca.SX.sym("t"), ca.SX.sym("p", n_p)
    y0, phi_prev = head_pose_expr(mid, t, p, chain.head_length_m, head, newton_steps)
    x = chain.head_length_m * ca.cos(phi_prev)
    y = y0 + chain.head_length_m * ca.sin(phi_prev)
    q = []
    for i, length in enumerate(chain.lengths_m):
        xn = _intersect(mid, t, p, x, y, length, newton_steps)
        yn = mid(xn, t, p)[0]
        phi = ca.atan2(yn - y, xn - x)
        q.append(phi - phi_prev - chain.theta_offset_rad[i])
        x, y, phi_prev = x + length * ca.cos(phi), y + length * ca.sin(phi), phi
    qv = ca.vertcat(*q)
    dq = ca.jtimes(qv, t, ca.SX(1))
    ddq = ca.jtimes(dq, t, ca.SX(1))
    return ca.Function("joint_motion", [t, p], [qv, dq, ddq], ["t", "p"], ["q", "dq", "ddq"])


def evaluate_motion(
    motion: ca.Function, t: Sequence[float] | np.ndarray, p: Sequence[float] | np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Evaluate "joint_motion" at all times ``t`` (s) in one mapped call.

    Returns q, dq, ddq as ``(N, n)`` arrays; GaitError if any value is not
    finite (no NaN leaves the library).
    """
    ta = np.atleast_1d(np.asarray(t, dtype=float))
    pa = np.asarray(p, dtype=float).reshape(-1, 1)
    if not (np.isfinite(ta).all() and np.isfinite(pa).all()):
        raise GaitError(
            "joint motion needs finite times and parameters", [BadValue("t, p", "non-finite", "finite numbers")]
        )
    mapped = _MAPPED.get((id(motion), ta.size), lambda: (motion, motion.map(ta.size, "serial")))[1]
    outs = mapped(ta.reshape(1, -1), pa)
    q, dq, ddq = (np.asarray(o).T for o in outs)
    if not (np.isfinite(q).all() and np.isfinite(dq).all() and np.isfinite(ddq).all()):
        bad = int(np.argwhere(~np.isfinite(np.hstack([q, dq, ddq])))[0, 0])
        raise GaitError(
            "the chain fit produced a non-finite value",
            [BadValue("t", float(ta[bad]), "a time where the midline meets the chain")],
        )
    return q, dq, ddq
