"""Random valid planar fish models for property tests (a model table, as a TOML file reads)."""

from __future__ import annotations

from collections.abc import Sequence

from symfish.model import FishModel, parse_model

__all__ = ["fish_table", "random_fish", "SERVO", "WATER", "CALIBRATION"]

SERVO = {
    "stall_torque_N_m": 1.108,
    "no_load_speed_rad_s": 5.24,
    "voltage_V": 6.0,
    "mass_kg": 0.061,
    "torque_limit_fraction": 0.5,
}
WATER = {
    "density_kg_m3": 1000.0,
    "gravity_m_s2": 9.81,
    "added_mass_coefficient": 1.0,
    "drag_coefficient": 1.5,
    "friction_coefficient": 0.02,
    "source": "test",
}
#: a joint's servo calibration (µs) in the test models
CALIBRATION = {
    "neutral_us": 1500,
    "us_per_rad": 572.96,
    "direction": 1,
    "min_us": 900,
    "max_us": 2100,
    "deadband_us": 3,
}


def fish_table(name: str, masses: Sequence[float], lengths: Sequence[float], spans: Sequence[float]) -> dict:
    """A planar chain: link i a slender box of the given mass (kg), length (m) and span (m).

    COM and geometric centre at mid-link, yaw inertia ``m ℓ²/12 + m s²/24``, neutral
    buoyancy (volume = mass/ρ), every joint an HS-5646WP with ±0.9 rad.
    """
    links = []
    for i, (m, ell, s) in enumerate(zip(masses, lengths, spans, strict=True)):
        izz = m * ell * ell / 12.0
        ixx = m * s * s / 24.0
        links.append(
            {
                "name": f"link{i}",
                "mass_kg": m,
                "com_m": [ell / 2, 0.0, 0.0],
                "inertia_kg_m2": [ixx, izz + ixx, izz + ixx, 0.0, 0.0, 0.0],
                "length_m": ell,
                "centre_m": [ell / 2, 0.0, 0.0],
                "span_m": s,
                "volume_m3": m / 1000.0,
            }
        )
    joints = [
        {
            "name": f"joint{i + 1}",
            "servo": "S",
            "theta_offset_rad": 0.0,
            "d_m": 0.0,
            "a_m": -ell,
            "alpha_rad": 0.0,
            "angle_min_rad": -0.9,
            "angle_max_rad": 0.9,
            "calibration": dict(CALIBRATION),
        }
        for i, ell in enumerate(lengths[1:])
    ]
    return {
        "model": {"name": name, "base": "planar"},
        "water": WATER,
        "servos": {"S": SERVO},
        "links": links,
        "joints": joints,
    }


def random_fish(masses: Sequence[float], lengths: Sequence[float], spans: Sequence[float]) -> FishModel:
    """The validated model of :func:`fish_table` (its name encodes the draw, for caching)."""
    tag = "-".join(f"{m:.4g}_{ell:.4g}_{s:.4g}" for m, ell, s in zip(masses, lengths, spans, strict=True))
    return parse_model(fish_table(f"random-{tag}", masses, lengths, spans), sha256=tag)
