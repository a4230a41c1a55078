"""Re-export of :mod:`symfish.water.skin_friction` (the water physics lives in :mod:`symfish.water`)."""

from symfish.water.skin_friction import BLASIUS_LOCAL, FRICTION_LAWS, friction_speed, laminar_factor, with_friction_law

__all__ = ["FRICTION_LAWS", "BLASIUS_LOCAL", "friction_speed", "laminar_factor", "with_friction_law"]
