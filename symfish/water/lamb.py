"""Added mass of the head and the caudal fin as bodies of finite size (not strips).

Head: Lamb's coefficients of a prolate spheroid (below). Fin: a thin plate of
chord ℓ and span s moving normal to itself has the added mass ``C_A ρ (π/4) a² b``
(a ≤ b its sides; DNV-RP-C205 Table A-2, after Meyerhoff 1970), which for a
fin whose span exceeds its chord is far below strip theory's ``¼ π ρ s² ℓ``
(srl_tendon_fish's fin plate: 0.06 × 0.20 m, 0.25 of it): :func:`fin_reduction`, applied
with the ``fin_added_mass`` term to the last link's entrained water and to the
trailing-edge mass (both still times the fitted ``added_mass``, ``Cm``).

Strip theory (each section's ``¼ π ρ s²`` per unit length, :func:`symfish.derive.params.entrained_water`)
is exact for a slender body and overstates the lateral added mass and yaw
added inertia of a short, deep one — the srl_tendon_fish's head + body is
0.362 m long and 0.10 m high — and gives it no axial (surge) added mass at
all. Lamb (*Hydrodynamics*, 6th ed., 1932, §373; Newman, *Marine
Hydrodynamics*, 1977, §4.15) solved the prolate spheroid of semi-axes
``a > b`` exactly: with ``e = √(1 − b²/a²)``,

``α₀ = 2(1 − e²)/e³ · (½ ln((1 + e)/(1 − e)) − e)``,
``β₀ = 1/e² − (1 − e²)/(2e³) · ln((1 + e)/(1 − e))``,

* axial: ``k₁ = α₀/(2 − α₀)`` of the displaced mass ``ρV``;
* lateral: ``k₂ = β₀/(2 − β₀)`` of ``ρV`` (strip theory: ``ρV``, so ``k₂`` is the ratio 3-D/strip);
* yaw: ``k' = e⁴(β₀ − α₀) / ((2 − e²)(2e² − (2 − e²)(β₀ − α₀)))`` of the displaced
  fluid's moment of inertia (strip theory: all of it, so ``k'`` is again the ratio).

(a/b = 2: 0.210, 0.702, 0.240; the sphere: ½, ½, 0; slender: 0, 1, 1.)

:func:`head_water` applies them to the head link (link 0) when a model names
the ``head_added_mass`` term: surge ``k₁(ℓ/d) ρ V``, sway ``k₂(ℓ/s_z)`` times
the strip value ``¼ π ρ s_z² ℓ`` (heave likewise with ``s_y``), yaw
``k'(ℓ/s_z)`` times the strip value ``m_y ℓ²/12``, roll as strip theory —
all from geometry, none scaled by the fitted ``added_mass`` coefficient
(which then is the tail's). ASSUMED: the head's box of constant section
reduces like the spheroid of the same length-to-height ratio (the longitudinal
reduction of ship hulls, Lewis 1929, is of the same size); ``d = √(s_y s_z)``;
``V`` the link's volume (the elliptic prism's when the file gives none).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "LambCoefficients",
    "lamb_coefficients",
    "head_water",
    "HeadWater",
    "PLATE_CA",
    "plate_coefficient",
    "fin_reduction",
]


class LambCoefficients(NamedTuple):
    """Lamb's added-mass coefficients of a prolate spheroid: axial ``k1``, lateral ``k2``, yaw ``k_yaw``."""

    k1: float
    k2: float
    k_yaw: float


def lamb_coefficients(aspect: float) -> LambCoefficients:
    """``(k₁, k₂, k')`` of a prolate spheroid of length-to-diameter ratio ``aspect = a/b`` (≥ 1)."""
    if aspect < 1.0:
        raise ValueError(f"aspect ratio {aspect} < 1 (a prolate spheroid's a/b)")
    if aspect - 1.0 < 1e-6:  # the sphere (the series' limit)
        return LambCoefficients(0.5, 0.5, 0.0)
    e2 = 1.0 - 1.0 / aspect**2
    e = math.sqrt(e2)
    log = math.log((1.0 + e) / (1.0 - e))
    alpha = 2.0 * (1.0 - e2) / e**3 * (0.5 * log - e)
    beta = 1.0 / e2 - (1.0 - e2) / (2.0 * e**3) * log
    k_yaw = e2 * e2 * (beta - alpha) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta - alpha)))
    return LambCoefficients(alpha / (2.0 - alpha), beta / (2.0 - beta), k_yaw)


class HeadWater(NamedTuple):
    """The head's entrained water in its frame (kg along x, y, z; kg·m² about y, z) and the factors used."""

    mass_x: float
    mass_y: float
    mass_z: float
    inertia_y: float
    inertia_z: float
    along_z: LambCoefficients
    along_y: LambCoefficients


def head_water(length_m: float, section_m: tuple[float, float], volume_m3: float, density_kg_m3: float) -> HeadWater:
    """Lamb-corrected entrained water of the head link (module docstring)."""
    sy, sz = section_m
    volume = volume_m3 if volume_m3 > 0 else 0.25 * math.pi * sy * sz * length_m
    strip = 0.25 * math.pi * density_kg_m3 * length_m
    lz = lamb_coefficients(max(1.0, length_m / sz))  # sway pushes the extent along z
    ly = lamb_coefficients(max(1.0, length_m / sy))  # heave pushes the extent along y
    axial = lamb_coefficients(max(1.0, length_m / math.sqrt(sy * sz)))
    my, mz = lz.k2 * strip * sz**2, ly.k2 * strip * sy**2
    iz = lz.k_yaw * strip * sz**2 * length_m**2 / 12.0
    iy = ly.k_yaw * strip * sy**2 * length_m**2 / 12.0
    return HeadWater(axial.k1 * density_kg_m3 * volume, my, mz, iy, iz, lz, ly)


#: rectangular flat plate moving normal to itself, sides a ≤ b: added mass ``C_A ρ (π/4) a² b`` —
#: (b/a, C_A) from DNV-RP-C205 (2010) Table A-2 (after Meyerhoff 1970); b/a → ∞ is the 2-D strip, 1
PLATE_CA = (
    (1.0, 0.579),
    (1.25, 0.642),
    (1.5, 0.690),
    (1.59, 0.704),
    (2.0, 0.757),
    (2.5, 0.801),
    (3.0, 0.830),
    (3.17, 0.840),
    (4.0, 0.872),
    (5.0, 0.897),
    (6.25, 0.917),
    (8.0, 0.934),
    (10.0, 0.947),
    (math.inf, 1.0),
)


def plate_coefficient(aspect: float) -> float:
    """``C_A`` of a rectangular plate of side ratio ``aspect = b/a ≥ 1`` (linear in a/b between the table's rows)."""
    if aspect < 1.0:
        raise ValueError(f"side ratio {aspect} < 1 (b/a of a plate, a the shorter side)")
    inv = [1.0 / b for b, _ in reversed(PLATE_CA)]
    return float(np.interp(1.0 / aspect, inv, [c for _, c in reversed(PLATE_CA)]))


def fin_reduction(chord_m: float, span_m: float) -> float:
    """The caudal fin's added mass as a plate, over strip theory's ``¼ π ρ s² ℓ`` (s the span, ℓ the
    chord): ``C_A(b/a) a² b / (s² ℓ)`` with a, b the shorter and longer of the two (ℓ ≪ s: ≈ ℓ/s)."""
    a, b = min(chord_m, span_m), max(chord_m, span_m)
    return plate_coefficient(b / a) * a * a * b / (span_m * span_m * chord_m)
