"""A calibrated model's fitted band: where its water was fitted, the optimiser's and the studies' safe default.

``symfish identify`` records in the calibrated file's ``[provenance]`` the
ranges of its recordings' measured tail-beat frequency (``band_tail_beat_hz``,
Hz, :func:`symfish.markers.summary.summarise`: ≈ 0.75 × the fishsim file
labels) and of their tail amplitude (``band_tail_amplitude_m``, m: the fin
marker's lateral amplitude in the head frame at the tail-beat frequency,
:func:`symfish.identify.beat.beat_figures`, the amplitude a body wave's tail
excursion is compared with). The band is where the coefficients are
evidence, not a claim that the physics fails outside it.

:func:`keep_in_band` puts a study's frequency and amplitude inside the band
(the default) and says so in one line; ``widen=True`` keeps them as asked and
returns a warning when they leave it. A model without a band (uncalibrated, or
calibrated before bands were recorded) is left alone.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from symfish.model.fish import FishModel

__all__ = ["FittedBand", "fitted_band", "keep_in_band", "clip_range", "band_text"]


@dataclass(frozen=True)
class FittedBand:
    """The fitted band of a calibrated model (None where the file records none)."""

    tail_beat_hz: tuple[float, float] | None
    tail_amplitude_m: tuple[float, float] | None
    recordings: tuple[str, ...]


def fitted_band(model: FishModel) -> FittedBand | None:
    """The band recorded in ``model``'s file, or None (no file, no calibration, no band)."""
    if not model.path or not Path(model.path).is_file():
        return None
    prov = tomllib.loads(Path(model.path).read_text(encoding="utf-8")).get("provenance")
    if not isinstance(prov, dict) or "band_tail_beat_hz" not in prov:
        return None

    def pair(key: str) -> tuple[float, float] | None:
        v = prov.get(key)
        return (float(v[0]), float(v[1])) if isinstance(v, list) and len(v) == 2 else None

    return FittedBand(
        pair("band_tail_beat_hz"), pair("band_tail_amplitude_m"), tuple(str(r) for r in prov.get("recordings", []))
    )


def band_text(band: FittedBand) -> str:
    """``tail-beat frequency 0.747–1.311 Hz, tail amplitude 0.098–0.105 m`` (what the band holds)."""
    parts = []
    if band.tail_beat_hz:
        parts.append(f"tail-beat frequency {band.tail_beat_hz[0]:.3g}–{band.tail_beat_hz[1]:.3g} Hz")
    if band.tail_amplitude_m:
        parts.append(f"tail amplitude {band.tail_amplitude_m[0]:.3g}–{band.tail_amplitude_m[1]:.3g} m")
    return ", ".join(parts)


def clip_range(lo: float, hi: float, band: tuple[float, float]) -> tuple[float, float]:
    """[lo, hi] ∩ band; the band's nearest edge (lo = hi) when they do not overlap."""
    a, b = max(lo, band[0]), min(hi, band[1])
    if a <= b:
        return a, b
    edge = band[0] if hi < band[0] else band[1]
    return edge, edge


def keep_in_band(
    model: FishModel,
    f_hz: tuple[float, float] | None = None,
    amplitude_m: tuple[float, float] | None = None,
    widen: bool = False,
) -> tuple[tuple[float, float] | None, tuple[float, float] | None, str, str]:
    """Frequency and amplitude ranges kept in ``model``'s band: ``(f, amplitude, note, warning)``.

    A single value is a range with lo = hi. ``note`` is the one line saying what
    was done ("" without a band); ``warning`` is "" unless ``widen`` left a
    range outside the band.
    """
    band = fitted_band(model)
    if band is None:
        return f_hz, amplitude_m, "", ""
    where = f"{model.name}'s calibrated band ({band_text(band)}; fitted on {', '.join(band.recordings)})"
    pairs = (
        (f_hz, band.tail_beat_hz, "tail-beat frequency", "Hz"),
        (amplitude_m, band.tail_amplitude_m, "tail amplitude", "m"),
    )
    handled = [name for r, b, name, _ in pairs if r is not None and b is not None]
    what = " and ".join(handled) or "nothing"
    if widen:
        outside = [
            f"{name} {r[0]:.3g}–{r[1]:.3g} {unit}"
            for r, b, name, unit in pairs
            if r is not None and b is not None and (r[0] < b[0] - 1e-12 or r[1] > b[1] + 1e-12)
        ]
        warning = f"outside {where}: {', '.join(outside)} — the coefficients are no evidence there" if outside else ""
        return f_hz, amplitude_m, f"{what} not kept inside {where}: widened as asked", warning
    kept = [clip_range(*r, b) if r is not None and b is not None else r for r, b, *_ in pairs]
    return kept[0], kept[1], f"{what} kept inside {where} (widen it explicitly to leave it)", ""
