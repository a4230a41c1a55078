"""The gait stage's named choices — standard library only, so the command line lists them
without loading the stage."""

from __future__ import annotations

__all__ = ["METHODS", "ENVELOPES"]

#: wave → joints fits: ``qp`` (joint-angle and speed limits) or ``closed-form`` (unconstrained)
METHODS = ("qp", "closed-form")
#: servo limits: the DC-motor torque–speed line or a flat torque limit
ENVELOPES = ("torque-speed", "flat")
