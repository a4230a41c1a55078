"""Sphinx configuration of the symfish documentation (``make docs``; built by tests/test_docs.py too).

No network at build time: no intersphinx, nothing fetched. The notebooks
(``notebooks/*.ipynb``, linked in as ``docs/notebooks``) are executed by
myst-nb during the build, once, and a cell error fails it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))

import symfish  # noqa: E402

project = "symfish"
author = "the symfish developers"
copyright = "2026, the symfish developers"  # noqa: A001
release = symfish.__version__
version = release

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "symfish_docs",
]

root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "notebooks/README.md"]
html_theme = "furo"
html_title = f"symfish {release}"
html_static_path: list[str] = []
pygments_style = "sphinx"

# MyST: markdown pages with $math$, definition lists, ::: fences, heading anchors for links.
myst_enable_extensions = ["dollarmath", "deflist", "colon_fence", "attrs_inline"]
myst_heading_anchors = 3

# Notebooks: executed once per build (a fresh kernel each), a failing cell fails the build.
nb_execution_mode = os.environ.get("SYMFISH_DOCS_EXECUTE", "force")
# "cache": outputs from the jupyter-cache at $SYMFISH_DOCS_CACHE where they match (tests/test_docs.py
# fills one in parallel first), a notebook not found there is executed here
nb_execution_cache_path = os.environ.get("SYMFISH_DOCS_CACHE", "")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# API reference from the docstrings (numpy-style sections through napoleon, see _ext/symfish_docs.py).
autodoc_default_options = {"members": True, "undoc-members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"

# Unresolved references fail the build; names of libraries outside symfish (no intersphinx
# without network) are the only ones let through.
nitpicky = True
nitpick_ignore_regex = [
    (
        r"py:.*",
        r"(np|numpy|ca|casadi|xr|xarray|pd|pandas|se|symengine|sp|sympy|mpl|matplotlib|plt|scipy"
        r"|serial|rich|pathlib|collections|typing|types|ctypes|concurrent|dask|distributed|argparse"
        r"|threading|subprocess|io|os|enum|dataclasses|datetime|numbers|tomllib|xml|PIL"
        r"|threadpoolctl|qpsolvers|osqp|pinocchio|pin|mujoco|abc|json|contextlib|binascii|fcntl|hashlib|math|functools|itertools|weakref|shutil|tempfile|signal|socket|selectors|struct|zlib|cobs)(\..*)?",
    ),
    (
        r"py:class",
        r"(Path|Callable|Iterable|Iterator|Sequence|Mapping|MutableMapping|Any|TypeVar"
        r"|NDArray|ArrayLike|Literal|Self|Generator|Hashable|Event|Popen)",
    ),
    (r"py:.*", r"symfish\..*\.[A-Z]"),  # TypeVars
    (r"py:class", r"(tuple|dict|list|set|frozenset|type)\[.*"),  # builtin generics split by autodoc
    (r"py:func", r"fcntl\..*"),
]
