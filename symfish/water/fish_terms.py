"""Optional hydrodynamic terms a model names in ``[water] terms`` (each with its reference and its test)."""

from __future__ import annotations

from symfish.water.terms import Term

__all__ = ["OPTIONAL_TERMS"]

#: name → term; each one's coefficients are in :data:`symfish.water.catalogue.OPTIONAL`
OPTIONAL_TERMS: dict[str, Term] = {}
