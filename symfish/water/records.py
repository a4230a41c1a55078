"""A model's hydrodynamic coefficients as named records (value, physical range and source, units, key).

:func:`coefficient_records` is the one list every consumer reads — the swim's
runtime input ``c`` is its values in its order (:func:`coefficient_names`,
:func:`default_coefficients`), identify fits and bounds by name, the
calibrated-file writer writes each record's ``key``. A model whose ``[water]``
names no optional term has exactly today's four, ``(added_mass, drag,
friction, trailing_edge)``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from symfish.model.fish import FishModel
from symfish.water.catalogue import CORE, CoefficientSpec, spec, term_specs

__all__ = [
    "Coefficient",
    "coefficient_records",
    "coefficient_names",
    "default_coefficients",
    "record",
    "with_coefficients",
    "with_terms",
]

_CORE_FIELDS = {
    "added_mass": "added_mass_coefficient",
    "drag": "drag_coefficient",
    "friction": "friction_coefficient",
    "trailing_edge": "trailing_edge_scale",
}


@dataclass(frozen=True)
class Coefficient:
    """A coefficient of a model: its spec (range, source, units, key) and the model file's value."""

    spec: CoefficientSpec
    value: float

    @property
    def name(self) -> str:
        """Runtime name (``"drag"``)."""
        return self.spec.name

    @property
    def key(self) -> str:
        """Its ``[water]`` key (``"drag_coefficient"``)."""
        return self.spec.key

    @property
    def range(self) -> tuple[float, float]:
        """Physical range (lo, hi), in :attr:`units`."""
        return (self.spec.lo, self.spec.hi)

    def as_dict(self) -> dict:
        """JSON-able record."""
        s = self.spec
        return {
            "name": s.name,
            "key": s.key,
            "value": self.value,
            "range": [s.lo, s.hi],
            "range_source": s.source,
            "units": s.units,
            "identifiable": s.identifiable,
            "term": s.term,
        }


def coefficient_records(model: FishModel) -> tuple[Coefficient, ...]:
    """The model's coefficients: today's four, then the optional terms' (module docstring)."""
    w = model.water
    core = tuple(Coefficient(spec(s.name, w.friction_law), float(getattr(w, _CORE_FIELDS[s.name]))) for s in CORE)
    extra = dict(w.extra)
    return core + tuple(Coefficient(s, float(extra.get(s.key, s.default))) for s in term_specs(w.terms))


def coefficient_names(model: FishModel) -> tuple[str, ...]:
    """Runtime coefficient names, in the order of the swim's ``c`` input."""
    return tuple(r.name for r in coefficient_records(model))


def default_coefficients(model: FishModel) -> np.ndarray:
    """The model file's coefficient vector (:func:`coefficient_names` order)."""
    return np.array([r.value for r in coefficient_records(model)])


def record(model: FishModel, name: str) -> Coefficient:
    """The record of coefficient ``name``; KeyError when the model has none of that name."""
    for r in coefficient_records(model):
        if r.name == name:
            return r
    raise KeyError(name)


def with_coefficients(model: FishModel, values: dict[str, float], tag: str = "") -> FishModel:
    """``model`` with the named coefficients replaced (its hash suffixed by ``tag``, default the values)."""
    w = model.water
    core = {_CORE_FIELDS[k]: float(v) for k, v in values.items() if k in _CORE_FIELDS}
    keys = {r.name: r.key for r in coefficient_records(model)}
    extra = dict(w.extra)
    extra.update({keys[k]: float(v) for k, v in values.items() if k not in _CORE_FIELDS})
    water = dataclasses.replace(w, **core, extra=tuple(sorted(extra.items())))
    suffix = tag or ",".join(f"{k}={v!r}" for k, v in sorted(values.items()))
    return dataclasses.replace(model, water=water, sha256=f"{model.sha256}:{suffix}")


def with_terms(model: FishModel, terms: tuple[str, ...], friction_law: str | None = None) -> FishModel:
    """``model`` swum with the optional ``terms`` (their coefficients at the file's values or their
    defaults) and, if given, another friction law (whose coefficient then starts at its default)."""
    w = model.water
    changes: dict = {"terms": tuple(terms)}
    if friction_law is not None and friction_law != w.friction_law:
        changes.update(friction_law=friction_law, friction_coefficient=spec("friction", friction_law).default)
    water = dataclasses.replace(w, **changes)
    tag = f"terms={','.join(terms)}" + (f",friction_law={friction_law}" if friction_law else "")
    return dataclasses.replace(model, water=water, sha256=f"{model.sha256}:{tag}")
