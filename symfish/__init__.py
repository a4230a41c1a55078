"""symfish: the physics of a robotic fish, turned into optimal servo commands."""

from symfish.errors import SymfishError

__version__ = "0.1.0"

__all__ = ["SymfishError", "__version__"]
