"""Which terms a model swims with: today's five, then the optional ones its ``[water] terms`` names."""

from __future__ import annotations

from symfish.model.fish import FishModel
from symfish.water.fin_terms import FinSeparation
from symfish.water.fish_terms import (
    BoundaryLayerThinning,
    FinAddedMass,
    HeadAddedMass,
    HeadFormDrag,
    SweptAreaDrag,
    TrailingEdgeStall,
)
from symfish.water.terms import CORE_TERMS, Term

__all__ = ["model_terms", "OPTIONAL_TERMS"]


#: name → term; each one's coefficients are in :data:`symfish.water.catalogue.OPTIONAL`
OPTIONAL_TERMS: dict[str, Term] = {
    t.name: t
    for t in (
        HeadFormDrag(),
        BoundaryLayerThinning(),
        SweptAreaDrag(),
        TrailingEdgeStall(),
        HeadAddedMass(),
        FinAddedMass(),
        FinSeparation(),
    )
}


def model_terms(model: FishModel) -> tuple[Term, ...]:
    """The model's terms in summation order (:data:`~symfish.water.terms.CORE_TERMS`, then its optional ones)."""
    return CORE_TERMS + tuple(OPTIONAL_TERMS[name] for name in model.water.terms)
