"""symfish: the physics of a robotic fish, turned into optimal servo commands."""

from symfish.infra.caches import clear_caches
from symfish.infra.errors import SymfishError

__version__ = "0.1.0"

__all__ = ["SymfishError", "__version__", "clear_caches"]
