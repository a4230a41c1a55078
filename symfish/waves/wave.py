"""The :class:`Wave` object: a family plus validated parameter values.

Units: x in metres from the nose (0) to the tail (L), t in seconds, h in
metres; parameters in SI (the frequency in Hz, the wave number in rad/m, found
by role: :attr:`Wave.frequency_hz`, :attr:`Wave.wave_number`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from symfish.infra.errors import BadValue, WaveError
from symfish.waves.registry import Family, get_family

__all__ = ["Wave", "WaveDerivatives", "make_wave"]


@dataclass(frozen=True)
class WaveDerivatives:
    """The midline and its exact (AD) derivatives at the requested (x, t).

    h (m), h_t = ∂h/∂t (m/s), h_x = ∂h/∂x (1), h_tt = ∂²h/∂t² (m/s²),
    h_xt = ∂²h/∂x∂t (1/s), h_xx = ∂²h/∂x² (1/m); arrays of the broadcast
    shape of x and t (with a trailing axis (y, z) of 2 for a 3-D wave).
    """

    h: np.ndarray
    h_t: np.ndarray
    h_x: np.ndarray
    h_tt: np.ndarray
    h_xt: np.ndarray
    h_xx: np.ndarray


def _unwrap(a: np.ndarray) -> Any:
    return a[()] if a.ndim == 0 else a


@dataclass(frozen=True)
class Wave:
    """A body wave: ``family`` name, SI ``params``, body length ``L`` (m).

    ``direction="tailward"`` (default) makes the wave travel from the nose to
    the tail (phase kx − 2πft); ``"paper"`` gives the paper's printed forms
    (phase kx + 2πft, travelling toward the nose). Parameters are validated on
    construction (WaveError); missing ones take the family defaults.
    """

    family: str
    params: Mapping[str, float] = field(hash=False)
    L: float
    direction: str = "tailward"

    def __post_init__(self) -> None:
        fam = get_family(self.family)
        if self.direction not in ("tailward", "paper"):
            raise WaveError(
                f"wave {self.family!r}: unknown direction",
                [BadValue("direction", self.direction, "'tailward' or 'paper'")],
            )
        full = fam.validate(dict(self.params), self.L)
        object.__setattr__(self, "params", full)
        object.__setattr__(self, "L", float(self.L))

    @property
    def spec(self) -> Family:
        """The registered :class:`Family`."""
        return get_family(self.family)

    @property
    def p(self) -> np.ndarray:
        """Parameter vector in the family's :attr:`Family.param_names` order."""
        return np.array([self.params[n] for n in self.spec.param_names])

    @property
    def frequency_hz(self) -> float | None:
        """The tail-beat frequency (Hz): the parameter of the family's frequency role, or None."""
        name = self.spec.frequency
        return None if name is None else float(self.params[name])

    @property
    def wave_number(self) -> float | None:
        """The wave number (rad/m): the parameter of the family's wave-number role, or None."""
        name = self.spec.wave_number
        return None if name is None else float(self.params[name])

    @property
    def period(self) -> float:
        """Tail-beat period 1/f (s); WaveError if the family has no frequency role."""
        f = self.frequency_hz
        if f is None:
            raise WaveError(
                f"wave {self.family!r} has no frequency parameter (role 'frequency')",
                [BadValue("frequency", None, "a period needs a frequency > 0 (Hz)")],
            )
        return 1.0 / f

    @property
    def is_3d(self) -> bool:
        """True when the family has a vertical component h_z."""
        return self.spec.is_3d

    def h(self, x: Any, t: Any) -> Any:
        """Midline displacement h(x, t) (m); x (m) and t (s) broadcast.

        Lateral for a planar wave; ``(..., 2)`` (h_y, h_z) for a 3-D wave.
        """
        (h,) = self.spec.evaluate(x, t, self.p, self.L, self.direction, derivatives=False)
        return _unwrap(h)

    def components(self, x: Any, t: Any) -> tuple[Any, Any]:
        """Lateral and vertical displacements ``(h_y, h_z)`` (m); h_z = 0 for a planar wave."""
        (h,) = self.spec.evaluate(x, t, self.p, self.L, self.direction, derivatives=False)
        if self.is_3d:
            return _unwrap(h[..., 0]), _unwrap(h[..., 1])
        return _unwrap(h), _unwrap(np.zeros_like(h))

    def derivatives(self, x: Any, t: Any) -> WaveDerivatives:
        """h and its exact AD derivatives at (x, t), see :class:`WaveDerivatives`."""
        outs = self.spec.evaluate(x, t, self.p, self.L, self.direction, derivatives=True)
        return WaveDerivatives(*(_unwrap(o) for o in outs))

    def expr(self, x: Any, t: Any) -> Any:
        """h(x, t) as a CasADi expression of symbols x, t (SX or MX), numeric params."""
        return self.spec.expr(x, t, self.params, self.L, self.direction)

    def replace(self, **params: float) -> Wave:
        """A copy with some parameters changed (validated again)."""
        return dataclasses.replace(self, params={**self.params, **params})


def make_wave(name: str, L: float, direction: str = "tailward", **params: float) -> Wave:
    """Build a validated :class:`Wave` of family ``name`` for a body of length L (m)."""
    return Wave(name, params, L, direction)
