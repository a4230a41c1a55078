"""Hypothesis strategies that mutate a file's bytes or its parsed document, and a tiny TOML writer.

A mutation of a document (nested dicts and lists, as ``tomllib``/``json``
return) picks one node and deletes it, replaces it with a hostile leaf (NaN,
±inf, ±1e300, huge integers, negative numbers, unicode text, a wrong type),
wraps it in nesting (up to 200 levels: deeper is the corpus's job, past Python's
recursion) or doubles a list. A mutation of bytes truncates,
overwrites, inserts or deletes a span, or inserts unicode text. Every input
stays small: the bundled file plus at most a few hundred bytes. Documents are written
back as TOML with :func:`symfish.interop.extension.toml_value`.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable
from typing import Any

from hypothesis import strategies as st

from symfish.infra.errors import SymfishError
from symfish.interop.extension import toml_value

__all__ = ["LEAVES", "mutated_bytes", "mutated_document", "toml_text", "ends_in_symfish_error_or"]

#: hostile values a field may be given
LEAVES = st.one_of(
    st.sampled_from(
        [
            math.nan,
            math.inf,
            -math.inf,
            1e300,
            -1e300,
            1e-300,
            -1.0,
            0.0,
            -0,
            2**64,
            -(2**70),
            "",
            "é∂ƒ\u202e🐟",
            "nan",
            [],
            {},
            True,
            [math.nan, 1.0, 2.0],
            [1e300, 0.0, 0.0],
        ]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**80), max_value=2**80),
    st.text(max_size=12),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=7),
)


def _nodes(doc: Any, max_depth: int = 8) -> list[tuple]:
    """Key paths (dict keys, list indices) of ``doc``'s nodes down to ``max_depth``, the root excluded."""
    out: list[tuple] = []
    stack: list[tuple[Any, tuple]] = [(doc, ())]
    while stack:
        value, path = stack.pop()
        if len(path) >= max_depth:
            continue
        items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
        for key, child in items:
            out.append((*path, key))
            stack.append((child, (*path, key)))
    return sorted(out, key=repr)


def _copy(value: Any) -> Any:
    return dict(value) if isinstance(value, dict) else list(value) if isinstance(value, list) else value


def _apply(doc: Any, path: tuple, kind: str, leaf: Any, depth: int) -> Any:
    """``doc`` with the node at ``path`` mutated; the containers on the path are copied, the rest shared."""
    doc = _copy(doc)
    parent = doc
    for key in path[:-1]:
        parent[key] = _copy(parent[key])
        parent = parent[key]
    key = path[-1]
    if kind == "delete":
        del parent[key]
    elif kind == "replace":
        parent[key] = leaf
    elif kind == "nest":
        value = parent[key]
        for _ in range(depth):
            value = [value]
        parent[key] = value
    elif kind == "double" and isinstance(parent[key], list):
        parent[key] = parent[key] + parent[key]
    elif kind == "add" and isinstance(parent[key], dict):
        parent[key] = {**parent[key], "é_unknown": leaf}
    return doc


@st.composite
def mutated_document(draw: st.DrawFn, doc: Any, max_mutations: int = 3) -> Any:
    """``doc`` with 1 to ``max_mutations`` mutations (module docstring)."""
    for _ in range(draw(st.integers(1, max_mutations))):
        nodes = _nodes(doc)
        if not nodes:
            break
        path = draw(st.sampled_from(nodes))
        kind = draw(st.sampled_from(["delete", "replace", "replace", "replace", "nest", "double", "add"]))
        doc = _apply(doc, path, kind, draw(LEAVES), draw(st.sampled_from([1, 3, 40, 200])))
    return doc


@st.composite
def mutated_bytes(draw: st.DrawFn, raw: bytes) -> bytes:
    """``raw`` with one byte-level mutation (module docstring)."""
    kind = draw(st.sampled_from(["truncate", "overwrite", "insert", "delete", "unicode"]))
    at = draw(st.integers(0, max(len(raw) - 1, 0)))
    if kind == "truncate":
        return raw[:at]
    if kind == "unicode":
        return raw[:at] + draw(st.text(min_size=1, max_size=20)).encode("utf-8", "surrogatepass") + raw[at:]
    span = draw(st.binary(min_size=1, max_size=64))
    if kind == "overwrite":
        return raw[:at] + span + raw[at + len(span) :]
    if kind == "insert":
        return raw[:at] + span + raw[at:]
    return raw[:at] + raw[at + len(span) :]


def toml_text(doc: dict) -> str:
    """``doc`` as TOML, one ``key = value`` line per top-level key (inline tables and arrays)."""
    return "".join(f"{json.dumps(str(k))} = {toml_value(v)}\n" for k, v in doc.items())


def ends_in_symfish_error_or(call: Callable[[], Any], valid: Callable[[Any], None]) -> str:
    """Run ``call``: a SymfishError is a good end, so is a result ``valid`` accepts; anything else
    (another exception, a numeric warning) fails. Returns ``"error"`` or ``"valid"``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = call()
        except SymfishError:
            outcome = "error"
        else:
            valid(out)
            outcome = "valid"
    numeric = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert not numeric, f"a numeric warning reached the caller: {numeric[0].message}"
    return outcome
