"""Model + wave → gait → servo torques → servo check, in one call.

:func:`checked_gait` is the gait job of ``symfish gait`` and the first half of
:func:`symfish.export.gait_table` (used by ``symfish export``, the demo,
``symfish optimize --export`` and the notebooks). :class:`GaitOptions` holds
the settings these share.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from symfish.gait.gait import Gait
from symfish.gait.generate import solve_gait
from symfish.gait.servo import ServoCheck, check_servos
from symfish.gait.torques import Torques, gait_torques
from symfish.model.fish import FishModel
from symfish.waves import Wave

__all__ = ["GaitOptions", "CheckedGait", "checked_gait"]


@dataclass(frozen=True)
class GaitOptions:
    """How a wave becomes a checked gait.

    ``rate_hz`` gait samples per second (Hz); ``method`` the fit ("qp": joint
    angle and speed limits, "closed-form": unconstrained; ``symfish.export``
    adds "chord", the swimmer's fit); ``envelope`` the servo limit checked
    ("torque-speed" line or "flat" torque limit); ``forward_speed_m_s`` the
    head's steady speed for the torques (m/s).
    """

    rate_hz: float = 1000.0
    method: str = "qp"
    envelope: str = "torque-speed"
    forward_speed_m_s: float = 0.0


@dataclass(frozen=True)
class CheckedGait:
    """A model, its wave and gait, the servo torques and their check."""

    model: FishModel
    wave: Wave
    gait: Gait
    torques: Torques
    check: ServoCheck


def checked_gait(
    model: FishModel,
    wave: Wave,
    options: GaitOptions | None = None,
    periods: float = 1.0,
    gait: Gait | None = None,
    progress: Callable[[str], None] | None = None,
) -> CheckedGait:
    """Solve ``periods`` tail beats of ``wave`` on ``model`` (or take ``gait``) and check the servos."""
    options = options or GaitOptions()
    if gait is None:
        gait = solve_gait(
            model, wave, rate_hz=options.rate_hz, periods=periods, method=options.method, progress=progress
        )
    torques = gait_torques(model, gait, forward_speed_m_s=options.forward_speed_m_s)
    return CheckedGait(model, wave, gait, torques, check_servos(model, gait, torques, envelope=options.envelope))
