"""symfish: the physics of a robotic fish, turned into optimal servo commands."""

from symfish.infra.caches import clear_caches
from symfish.infra.errors import SymfishError
from symfish.infra.moved import install as _install_moved

_install_moved()  # old module paths answer with warn-once aliases (symfish.infra.moved)

__version__ = "0.1.0"

__all__ = ["SymfishError", "__version__", "clear_caches"]
