"""Sphinx directives of the symfish docs, generated from the code so they cannot go stale.

``symfish-api PACKAGE``: the package's docstring and every public submodule's
(``pkgutil``; names starting with ``_`` skipped), each with its members, so a
module added to the package appears in the reference without editing a page.

The Python domain's lookups are memoised (:class:`MemoPythonDomain`): with
``autodoc_typehints = "signature"`` every annotation is a reference that
Sphinx resolves by scanning every documented name when it is not one
(``float``, ``np.ndarray``, ``Path``): the same few names thousands of times.
The answers are Sphinx's own, computed once per question.

``symfish-model-fields``: the table of every field the model reader accepts
(:func:`symfish.model.parse_model`), with its type, range and default as the
reader checks them (recorded from the reader's own calls on a model that
uses every optional field) and its meaning from :mod:`model_fields`. A field
the reader accepts without a meaning there, or a meaning for a field the
reader does not accept, is a build warning (an error under ``-W``).
"""

from __future__ import annotations

import importlib
import pkgutil
import re

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.domains.python import PythonDomain
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

__all__ = ["MemoPythonDomain", "setup"]

LOG = logging.getLogger(__name__)


def public_submodules(package: str) -> list[str]:
    """Dotted names of the public modules and subpackages directly inside ``package``."""
    pkg = importlib.import_module(package)
    if not hasattr(pkg, "__path__"):
        return []
    return sorted(f"{package}.{m.name}" for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_"))


class ApiDirective(SphinxDirective):
    """``symfish-api symfish.swim``: automodule of the package and each public submodule."""

    required_arguments = 1
    option_spec = {"exclude": lambda text: text.split()}

    def run(self) -> list[nodes.Node]:
        package = self.arguments[0]
        skip = set(self.options.get("exclude", []))
        lines = [f".. automodule:: {package}", "   :no-members:", ""]
        for name in public_submodules(package):
            if name.rsplit(".", 1)[1] in skip:
                continue
            lines += [f"``{name}``", "-" * (len(name) + 4), "", f".. automodule:: {name}", ""]
        content = StringList(lines, source=f"<symfish-api {package}>")
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, content, node)
        return node.children


_LITERAL = re.compile(r"(``.+?``)")


def absolute_bars(app, what, name, obj, options, lines: list[str]) -> None:
    """``|x|`` in a docstring is an absolute value or a norm, never a reST substitution: escape it."""
    for i, line in enumerate(lines):
        if "|" not in line or line.lstrip().startswith(("|", "+")):
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts)


def numpy_sections(app, what, name, obj, options, lines: list[str]) -> None:
    """Numpy-style ``Parameters`` / ``Returns`` sections into fields (napoleon), nothing else.

    Only docstrings that have such a section (a line of dashes under a title)
    are rewritten: napoleon's own hook would also read the first line of every
    attribute and property docstring ("Nose-to-tail length: …") as a type.
    """
    if what in ("attribute", "data", "property") or not any(
        line.strip() and set(line.strip()) == {"-"} and len(line.strip()) >= 3 for line in lines
    ):
        return
    from sphinx.ext.napoleon import Config, NumpyDocstring

    config = Config(napoleon_use_rtype=False, napoleon_use_param=True, napoleon_use_ivar=True)
    lines[:] = NumpyDocstring(lines, config, app, what, name, obj, options).lines()


_TAILS: dict[int, dict[str, list[str]]] = {}


def _by_tail(objects) -> dict[str, list[str]]:
    """Documented names by their last component (rebuilt when the set of objects changes)."""
    key = len(objects)
    if key not in _TAILS:
        _TAILS.clear()
        index: dict[str, list[str]] = {}
        for name in objects:
            index.setdefault(name.rsplit(".", 1)[-1], []).append(name)
        _TAILS[key] = index
    return _TAILS[key]


def _candidates(objects, target: str, module: str | None) -> list[str]:
    """Documented names that ``target`` can mean: itself, a re-export's home, a unique suffix match."""
    if target in objects:
        return [target]
    if not target or " " in target or not target.replace(".", "").replace("_", "").isalnum():
        return []
    try:  # a re-exported name (symfish.waves.Wave) documented where it is defined
        parts = target.split(".")
        for cut in range(len(parts) - 1, 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except (ImportError, ValueError):
                continue
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
            home = f"{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', '')}"
            if home in objects:
                return [home]
            break
    except AttributeError:
        pass
    tail = target.split(".")[-1] if target.startswith("symfish.") else target
    found = list(_by_tail(objects).get(tail.split(".")[-1], ()))
    found = [name for name in found if name.endswith("." + tail)]
    if len(found) > 1 and module:  # the nearest to the referring module

        def shared(name: str) -> int:
            return len([a for a, b in zip(name.split("."), module.split("."), strict=False) if a == b])

        best = max(shared(n) for n in found)
        found = [n for n in found if shared(n) == best]
    return found


def _exists(target: str, module: str | None, cls: str | None) -> bool:
    """True when ``target`` names a real object: absolute, or in the referring module or class."""
    prefixes = [""] + [f"{module}.{cls}." if cls else ""] * bool(module) + [f"{module}."] * bool(module)
    for prefix in prefixes:
        parts = (prefix + target).split(".")
        for cut in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except (ImportError, ValueError):
                continue
            try:
                for attr in parts[cut:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                break
            return True
    return False


def resolve_short_names(app, env, node, contnode):
    """Resolve ``ExportError`` or ``symfish.waves.DEFAULT_WAVE`` to the one object they name.

    Docstrings name objects as the code imports them: unqualified, or through a
    package that re-exports them. A name of an object that exists but is not
    documented (not in its module's ``__all__``) is shown as code, unlinked. A
    name that fits no object at all — a typo, a renamed or removed function —
    stays unresolved (a warning, an error under -W).
    """
    if node.get("refdomain") != "py":
        return None
    from sphinx.util.nodes import make_refnode

    objects = env.get_domain("py").objects
    found = _candidates(objects, node["reftarget"], node.get("py:module"))
    if len(found) != 1:
        # a name that exists but is not part of the documented API (not in __all__) reads as code
        return contnode if _exists(node["reftarget"], node.get("py:module"), node.get("py:class")) else None
    entry = objects[found[0]]
    return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, found[0])


_FOUND: dict[tuple, list] = {}


def _forget(*_args) -> None:
    """Drop the memoised lookups (the documented objects may change while documents are read)."""
    _FOUND.clear()


class MemoPythonDomain(PythonDomain):
    """Sphinx's Python domain, with ``find_obj`` answered once per question while the objects stay the same."""

    def find_obj(self, env, modname, classname, name, type, searchmode=0):  # noqa: A002 - Sphinx's signature
        key = (id(self), len(self.objects), modname, classname, name, type, searchmode)
        if key not in _FOUND:
            _FOUND[key] = super().find_obj(env, modname, classname, name, type, searchmode)
        return list(_FOUND[key])


def setup(app):
    """Register the directives and the docstring and reference hooks."""
    app.add_domain(MemoPythonDomain, override=True)
    app.connect("env-before-read-docs", _forget)
    app.connect("env-updated", _forget)
    app.add_directive("symfish-api", ApiDirective)
    app.connect("autodoc-process-docstring", numpy_sections)
    app.connect("autodoc-process-docstring", absolute_bars)
    app.connect("missing-reference", resolve_short_names)
    from model_fields import ModelFieldsDirective

    app.add_directive("symfish-model-fields", ModelFieldsDirective)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
