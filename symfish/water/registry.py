"""Which terms a model swims with: today's five, then the optional ones its ``[water] terms`` names."""

from __future__ import annotations

from symfish.model import FishModel
from symfish.water.fish_terms import OPTIONAL_TERMS
from symfish.water.terms import CORE_TERMS, Term

__all__ = ["model_terms", "OPTIONAL_TERMS"]


def model_terms(model: FishModel) -> tuple[Term, ...]:
    """The model's terms in summation order (:data:`~symfish.water.terms.CORE_TERMS`, then its optional ones)."""
    return CORE_TERMS + tuple(OPTIONAL_TERMS[name] for name in model.water.terms)
