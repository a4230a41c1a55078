"""Separated flow at the caudal fin: the leading-edge suction a stalled fin loses (``fin_separation``).

Lighthill's (1971) trailing-edge force on the fin, ``F_te = −u M w_n + ½ (w_nᵀ M w_n) τ``
(:class:`symfish.water.terms.TrailingEdge`), is the force of a slender wing in
attached flow (Jones 1946, NACA Report 835): its normal part ``−u M w_n`` is
Jones' lift ``½ ρ S (π AR/2) |V|² sin α cos α`` on the fin (``M = ¼ π ρ s²``
per unit length, ``AR = s²/S``), and its axial part ``½ w_nᵀ M w_n`` is the
wing's *leading-edge suction*, ``½ ρ S (π AR/4) |V|² sin² α`` along the chord —
in slender-wing theory exactly half of ``C_L α`` (the induced drag being the
other half). Suction exists only while the flow turns round the leading edge
without separating. At the angles of attack of a fish beating at high
Strouhal number (tip ``α = atan(|w_n|/u)`` of 45–80° on srl_tendon_fish's
recordings) a sharp-edged plate separates at once: the suction is lost, and
the force of the separated plate is normal to it (Kirchhoff 1869 and Rayleigh
1876's free-streamline plate; Polhamus 1966, NASA TN D-3767, whose
leading-edge-suction analogy turns that suction into vortex lift only where a
swept edge holds a vortex; the resistive part of the normal force is
:class:`~symfish.water.terms.NormalDrag` on the fin). For a small-amplitude
wave ``h = a cos(kx − ωt)`` Lighthill's mean thrust ``¼ m a² (ω² − U² k²)`` is
then ``½ m a² U k (ω − U k)``: at slip ``U/V`` it keeps ``2 (U/V)/(1 + U/V)``
of it, so the loss is largest where the fish is least efficient (high
Strouhal number, low slip).

The term adds ``−σ · ½ (w_nᵀ M w_n) τ`` at the tail tip (σ = ``separation``,
the fraction of the suction lost; 0 = Lighthill's attached fin, 1 = a fully
separated leading edge), with the trailing-edge masses ``M`` the model's
(:func:`symfish.water.terms.trailing_edge_masses`, fitted ``added_mass`` and
``trailing_edge`` included).
"""

from __future__ import annotations

import casadi as ca

from symfish.model.fish import FishModel
from symfish.water.terms import Coefs, LinkMotion, PointTerm, TrailingEdge

__all__ = ["FinSeparation"]


class FinSeparation(PointTerm):
    """The leading-edge suction lost by a separated fin, ``−σ · ½ (w_nᵀ M w_n) τ`` at the tail tip (N;
    module docstring): with it the fin's trailing-edge force is ``−u M w_n + (1 − σ) · ½ (w_nᵀ M w_n) τ``."""

    name, owns, switch, group = "fin_separation", ("separation",), "trailing_edge", "fin_separation"

    def applies(self, model: FishModel, i: int) -> bool:
        return i == len(model.links) - 1

    def point(self, model: FishModel, k: LinkMotion, c: Coefs, eps: float) -> tuple[float, ca.SX]:
        s = -k.link.wetted_m / 2.0
        tau = k.frame[0]
        suction = ca.dot(TrailingEdge.force(model, k.point_velocity(s), k.frame, c), tau)  # M w_n ⊥ τ
        return s, -c["separation"] * suction * tau
