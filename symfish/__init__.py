"""symfish: the physics of a robotic fish, turned into optimal servo commands."""

from symfish.caches import clear_caches
from symfish.errors import SymfishError

__version__ = "0.1.0"

__all__ = ["SymfishError", "__version__", "clear_caches"]
