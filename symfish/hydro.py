"""Re-export of :mod:`symfish.water.hydro` (the water physics lives in :mod:`symfish.water`)."""

from symfish.water.hydro import (
    COEFFICIENT_NAMES,
    HydroOptions,
    build_hydro,
    build_hydro_terms,
    build_link_water,
    coefficient_names,
    default_coefficients,
    perimeter_m,
    trailing_edge_mass,
    trailing_edge_masses,
)

__all__ = [
    "HydroOptions",
    "build_hydro",
    "build_hydro_terms",
    "build_link_water",
    "trailing_edge_mass",
    "trailing_edge_masses",
    "perimeter_m",
    "COEFFICIENT_NAMES",
    "default_coefficients",
    "coefficient_names",
]
