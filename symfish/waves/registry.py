"""The body-wave family registry: parameters, validation, one definition per family.

A family is a *builder* ``builder(x, t, p, L) -> expression`` written once in
CasADi operations (``casadi.sin``, ``casadi.exp``, ``casadi.if_else``, …):
``x`` (m, from the nose) and ``t`` (s) are scalar CasADi symbols or
expressions, ``p`` maps each parameter name to a symbol/number, ``L`` is the
body length (m). The same builder serves

- symbolic use: :meth:`Family.expr` (SX or MX, for the optimiser), and
- numeric use: :meth:`Family.function` compiles it once per travelling
  direction into a named ``casadi.Function`` with exact AD derivatives;
  :meth:`Family.evaluate` runs it on NumPy arrays in blocks (no Python loop per
  sample).

``convention`` says which way the builder's wave travels as written:
``"paper"`` (phase ``kx + 2πft``, toward −x, as printed in the paper) or
``"tailward"`` (phase ``kx − 2πft``). Asking for the other direction evaluates
the builder at ``−t``. ``"standing"`` families ignore the direction.

3-D families (``components=2``) describe a midline with a lateral and a
vertical component: their builder returns the pair ``(h_y, h_z)`` (m) — wave
frame x from the nose to the tail, y to the fish's right, z up (see
:mod:`symfish.gait.chain`). Their :meth:`Family.expr` is the 2×1 column
``(h_y; h_z)``, :meth:`Family.function` has 2×1 outputs and
:meth:`Family.evaluate` arrays with a trailing axis of 2. Planar families
(``components=1``, the default) are the special case ``h_z = 0``: nothing
about them changes; :meth:`Family.expr_yz` gives both components of any family.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.chunked import chunk_function, run_chunks
from symfish.waves.params import FREQUENCY, GAIN, WAVE_NUMBER, ParamSpec, assign_roles

__all__ = [
    "DIRECTIONS",
    "DERIVATIVE_NAMES",
    "Builder",
    "ParamSpec",
    "Family",
    "register_family",
    "get_family",
    "families",
    "add_resolver",
    "family_key",
    "lookup",
]

#: Travelling directions: ``"tailward"`` (default, phase kx − 2πft) or ``"paper"``.
DIRECTIONS = ("tailward", "paper")
#: Outputs of the compiled derivative function, in order.
DERIVATIVE_NAMES = ("h", "h_t", "h_x", "h_tt", "h_xt", "h_xx")

Builder = Callable[[Any, Any, Mapping[str, Any], Any], Any]


def _sanitise(name: str) -> str:
    return re.sub(r"\W", "_", name)


@dataclass(frozen=True)
class Family:
    """A registered body-wave family (see the module docstring)."""

    name: str
    builder: Builder
    params: tuple[ParamSpec, ...]
    defaults: Mapping[str, float]
    convention: str = "tailward"
    doc: str = ""
    check: Callable[[Mapping[str, float]], list[BadValue]] | None = None
    components: int = 1
    listed: bool = True
    study: bool = True
    derived_from: Family | None = field(default=None, compare=False, repr=False)
    serial: int = field(default=0, compare=False)
    _cache: dict[Any, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def is_3d(self) -> bool:
        """True for a family with a vertical component h_z (``components == 2``)."""
        return self.components == 2

    @property
    def param_names(self) -> tuple[str, ...]:
        """Parameter names in parameter-vector order."""
        return tuple(s.name for s in self.params)

    def role(self, role: str) -> str | None:
        """The name of the parameter holding ``role`` (:mod:`symfish.waves.params`), or None."""
        return next((s.name for s in self.params if s.role == role), None)

    def role_index(self, role: str) -> int | None:
        """The position of ``role``'s parameter in the parameter vector, or None."""
        return next((i for i, s in enumerate(self.params) if s.role == role), None)

    @property
    def frequency(self) -> str | None:
        """The tail-beat frequency's parameter name (Hz), or None for a family without one."""
        return self.role(FREQUENCY)

    @property
    def wave_number(self) -> str | None:
        """The wave number's parameter name (rad/m), or None."""
        return self.role(WAVE_NUMBER)

    @property
    def gain(self) -> str | None:
        """The tail-amplitude gain's parameter name (1), or None."""
        return self.role(GAIN)

    def validate(self, params: Mapping[str, Any], L: Any) -> dict[str, float]:
        """Return the complete parameter dict (defaults filled in) or raise WaveError.

        Every problem is reported at once, each naming family, parameter,
        value and allowed range.
        """
        where = f"wave {self.name!r}"
        probs: list[BadValue] = []
        if not ParamSpec("L", "m", lo=0.0, lo_open=True).check(L):
            probs.append(BadValue(f"{where}: L", L, "body length, finite number > 0 (m)"))
        known = set(self.param_names)
        for name in params:
            if name not in known:
                probs.append(
                    BadValue(
                        f"{where}: {name}", params[name], f"unknown parameter; known: {', '.join(self.param_names)}"
                    )
                )
        full: dict[str, float] = {}
        for spec in self.params:
            value = params.get(spec.name, self.defaults.get(spec.name))
            if value is None:
                probs.append(BadValue(f"{where}: {spec.name}", None, f"missing; required {spec.allowed()}"))
            elif not spec.check(value):
                probs.append(BadValue(f"{where}: {spec.name}", value, spec.allowed()))
            else:
                full[spec.name] = float(value)
        if not probs and self.check is not None:
            probs.extend(BadValue(f"{where}: {p.field}", p.value, p.allowed) for p in self.check(full))
        if probs:
            raise WaveError(f"invalid parameters for wave family {self.name!r}", probs)
        return full

    def expr(self, x: Any, t: Any, p: Any, L: Any, direction: str = "tailward") -> Any:
        """The wave ``h(x, t)`` (m) as a CasADi expression (2×1 ``(h_y; h_z)`` if 3-D).

        ``p`` is a mapping name → value/symbol or a vector (SX/MX/DM/sequence)
        in :attr:`param_names` order; x, t, L may be SX, MX or numbers.
        """
        if direction not in DIRECTIONS:
            raise WaveError(
                f"unknown direction {direction!r}", [BadValue("direction", direction, f"one of {DIRECTIONS}")]
            )
        if not isinstance(p, Mapping):
            size = p.numel() if hasattr(p, "numel") else len(p)
            if size != len(self.params):
                raise WaveError(
                    f"wave {self.name!r}: parameter vector has the wrong size",
                    [BadValue("p", size, f"{len(self.params)} entries: " + ", ".join(self.param_names))],
                )
            p = {name: p[i] for i, name in enumerate(self.param_names)}
        missing = [n for n in self.param_names if n not in p]
        if missing:
            raise WaveError(
                f"wave {self.name!r}: missing parameters",
                [BadValue("p", missing, "a value or symbol for every parameter")],
            )
        t_eff = t if self.convention in (direction, "standing") else -t
        h = self.builder(x, t_eff, p, L)
        return ca.vertcat(*h) if self.is_3d and isinstance(h, (tuple, list)) else h

    def expr_yz(self, x: Any, t: Any, p: Any, L: Any, direction: str = "tailward") -> tuple[Any, Any]:
        """Lateral and vertical components ``(h_y, h_z)`` (m); ``h_z = 0`` for a planar family."""
        h = self.expr(x, t, p, L, direction)
        if self.is_3d:
            return h[0], h[1]
        return h, 0 * h

    def function(self, direction: str = "tailward") -> ca.Function:
        """Compiled scalar ``casadi.Function`` ``(x, t, p, L) -> (h, h_t, h_x, h_tt, h_xt, h_xx)``.

        Units: h m, h_t m/s, h_x 1, h_tt m/s², h_xt 1/s, h_xx 1/m; each
        output is 2×1 ``(y; z)`` for a 3-D family. Callable with MX/SX
        arguments to embed it in a larger expression.
        """
        key = ("scalar", direction)
        if key not in self._cache:
            x, t, L = ca.SX.sym("x"), ca.SX.sym("t"), ca.SX.sym("L")
            p = ca.SX.sym("p", len(self.params))
            h = self.expr(x, t, p, L, direction)
            d = ca.jacobian if self.is_3d else ca.gradient  # 2×1 columns for a 3-D family
            h_t, h_x = d(h, t), d(h, x)
            outs = ca.cse([h, h_t, h_x, d(h_t, t), d(h_x, t), d(h_x, x)])  # common subexpressions: ~25 % fewer ops
            self._cache[key] = ca.Function(
                f"wave_{_sanitise(self.name)}_{direction}",
                [x, t, p, L],
                outs,
                ["x", "t", "p", "L"],
                list(DERIVATIVE_NAMES),
            )
        return self._cache[key]

    def _chunk_function(self, direction: str, derivatives: bool) -> ca.Function:
        key = ("chunk", direction, derivatives)
        if key not in self._cache:
            self._cache[key] = chunk_function(self.function(direction), derivatives)
        return self._cache[key]

    def evaluate(
        self, x: Any, t: Any, p: Sequence[float], L: float, direction: str = "tailward", derivatives: bool = False
    ) -> list[np.ndarray]:
        """Evaluate on NumPy arrays (broadcast x and t); one array per output.

        With ``derivatives=False`` only ``[h]``; otherwise the six
        :data:`DERIVATIVE_NAMES`; a 3-D family's arrays have a trailing axis
        of 2 (y, z). Raises WaveError on non-finite inputs or
        outputs (no NaN/inf leaves the library).
        """
        xa, ta = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
        shape = xa.shape
        if not (np.isfinite(xa).all() and np.isfinite(ta).all()):
            raise WaveError(f"wave {self.name!r}: x and t must be finite numbers")
        pv = np.ascontiguousarray(p, dtype=float).ravel()
        if pv.size != len(self.params) or not np.isfinite(pv).all():
            raise WaveError(
                f"wave {self.name!r}: bad parameter vector",
                [BadValue("p", pv.tolist(), f"{len(self.params)} finite numbers: " + ", ".join(self.param_names))],
            )
        xf, tf = xa.ravel(), ta.ravel()
        rows = self.components
        outs = run_chunks(self._chunk_function(direction, derivatives), xf, tf, pv, L, rows)
        if not np.isfinite(outs).all():
            j = int(np.argwhere(~np.isfinite(outs))[0, 1])
            raise WaveError(
                f"wave {self.name!r} produced a non-finite value",
                [BadValue("(x, t)", (float(xf[j]), float(tf[j])), "finite output")],
            )
        tail = (rows,) if self.is_3d else ()
        return [o.reshape(shape + tail) for o in outs]


_REGISTRY: dict[str, Family] = {}
_SERIAL = itertools.count(1)  #: one number per registration, never reused (unlike id())
#: name → Family or None: derived families made on first use (e.g. ``"lh-cubic+roll"``)
_RESOLVERS: list[Callable[[str], Family | None]] = []


def _as_spec(p: str | ParamSpec) -> ParamSpec:
    return p if isinstance(p, ParamSpec) else ParamSpec(str(p))


def register_family(
    name: str,
    builder: Builder,
    params: Sequence[str | ParamSpec],
    defaults: Mapping[str, float] | None = None,
    *,
    convention: str = "tailward",
    doc: str = "",
    check: Callable[[Mapping[str, float]], list[BadValue]] | None = None,
    replace: bool = False,
    components: int = 1,
    roles: Mapping[str, str] | None = None,
    listed: bool = True,
    derived_from: Family | None = None,
    study: bool = True,
) -> Family:
    """Register a family; a plain string parameter means any finite number.

    ``roles`` maps a role (:mod:`symfish.waves.params`: ``"frequency"``,
    ``"wave_number"``, ``"amplitude"``, ``"gain"``) to the parameter holding
    it, e.g. ``{"frequency": "omega", "wave_number": "kappa"}`` (or give
    :class:`ParamSpec` objects their ``role``): every later stage finds the
    frequency and wave number by role, never by name. ``components=2``
    registers a 3-D family whose builder returns ``(h_y, h_z)`` (see the
    module docstring). ``listed=False`` keeps a family out of :func:`families`
    (one made for the library's own use, such as a study's gain-scaled copy),
    ``study=False`` out of the family comparisons (:func:`symfish.swim.options.p2p_families`);
    ``derived_from`` is the family it is built on: replacing that one makes
    this one stale, and :func:`get_family` derives it again. The builder is
    traced once with SX symbols here, so a broken builder fails at
    registration with a WaveError rather than at first use.
    """
    if not isinstance(name, str) or not name.strip():
        raise WaveError("a wave family needs a non-empty name", [BadValue("name", name, "str")])
    if name in _REGISTRY and not replace:
        raise WaveError(f"wave family {name!r} is already registered (pass replace=True)")
    if convention not in (*DIRECTIONS, "standing"):
        raise WaveError(
            f"wave family {name!r}: unknown convention",
            [BadValue("convention", convention, "'tailward', 'paper' or 'standing'")],
        )
    if components not in (1, 2):
        raise WaveError(
            f"wave family {name!r}: unknown component count",
            [BadValue("components", components, "1 (planar) or 2 (h_y, h_z)")],
        )
    specs, role_probs = assign_roles(tuple(_as_spec(p) for p in params), roles)
    if role_probs:
        raise WaveError(f"wave family {name!r}: bad parameter roles", role_probs)
    names = [s.name for s in specs]
    if len(set(names)) != len(names) or {"x", "t", "L"} & set(names):
        raise WaveError(
            f"wave family {name!r}: parameter names must be unique, not x/t/L",
            [BadValue("params", names, "unique names other than x, t, L")],
        )
    fam = Family(
        name,
        builder,
        specs,
        dict(defaults or {}),
        convention,
        doc,
        check,
        components,
        listed,
        study,
        derived_from,
        next(_SERIAL),
    )
    try:
        h = fam.expr(ca.SX.sym("x"), ca.SX.sym("t"), ca.SX.sym("p", len(specs)), ca.SX.sym("L"))
        ok = isinstance(h, (ca.SX, ca.MX, float, int)) and ca.SX(h).shape == (components, 1)
    except Exception as exc:  # a user builder can fail in any way: report it
        raise WaveError(f"wave family {name!r}: builder failed on CasADi symbols: {exc}") from exc
    if not ok:
        want = "scalar casadi.SX" if components == 1 else "a pair (h_y, h_z) of scalar SX"
        raise WaveError(
            f"wave family {name!r}: builder must return {want}", [BadValue("builder", type(h).__name__, want)]
        )
    _REGISTRY[name] = fam
    return fam


def get_family(name: str) -> Family:
    """The registered family called ``name``; WaveError lists the known ones.

    A name no family has yet is offered to the resolvers (see
    :func:`add_resolver`), which register derived families on first use.
    """
    try:
        fam = _REGISTRY[name]
        if not _stale(fam):
            return fam
        raise KeyError(name)  # built on a family since replaced: derive it again
    except (KeyError, TypeError):
        for resolve in _RESOLVERS if isinstance(name, str) else ():
            fam = resolve(name)
            if fam is not None:
                return fam
        raise WaveError(
            f"unknown wave family {name!r}", [BadValue("family", name, f"one of {', '.join(sorted(_REGISTRY))}")]
        ) from None


def add_resolver(resolve: Callable[[str], Family | None]) -> None:
    """Let ``resolve(name)`` register (and return) a derived family, or return None."""
    if resolve not in _RESOLVERS:
        _RESOLVERS.append(resolve)


def _stale(fam: Family) -> bool:
    """True when ``fam`` is built on a family no longer registered under its name."""
    parent = fam.derived_from
    while parent is not None:
        if _REGISTRY.get(parent.name) is not parent:
            return True
        parent = parent.derived_from
    return False


def lookup(name: str) -> Family | None:
    """The registered, current family ``name`` (none of those it is built on replaced since),
    or None; unlike :func:`get_family` it never derives one."""
    fam = _REGISTRY.get(name)
    return None if fam is None or _stale(fam) else fam


def family_key(name: str) -> tuple[str, int]:
    """``(name, serial)`` of the family ``name`` resolves to now: a cache key that changes
    when the family (or one it is built on) is registered again."""
    return name, get_family(name).serial


def families() -> tuple[str, ...]:
    """Names users may give ``--wave``, in registration order: every registered family
    except those made for the library's own use (``listed=False``)."""
    return tuple(n for n, fam in _REGISTRY.items() if fam.listed)
