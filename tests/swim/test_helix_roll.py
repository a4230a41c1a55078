"""Issue 13: a helical body wave rolls paper_fish_3d, and the roll changes sign with the handedness.

The fish rights itself (centre of mass ~2 mm below its centre of buoyancy), so
a helix's steady roll torque tilts it to a mean roll angle rather than spinning
it; the measure is the mean roll angle over the second half of a 4 s swim from
rest (the roll's gait-rate oscillation averages out). Measured: −4.4° for a
right-handed helix, +4.3° for a left-handed one, −0.1° for the planar lh-cubic.
"""

from __future__ import annotations

import numpy as np
import pytest

from symfish.model import load_model
from symfish.studies import run_swim
from symfish.waves import wave_for


def _mean_roll(family: str, **params: float) -> float:
    """Mean roll angle φ (rad) over 2–4 s of a 4 s swim of paper_fish_3d from rest."""
    model = load_model("paper_fish_3d")
    r = run_swim(model=model, wave=wave_for(model.body_length_m, family, params), duration_s=4.0).result
    return float(r.q[r.t >= 2.0, 5].mean())


@pytest.fixture(scope="module")
def rolls() -> dict[str, float]:
    return {
        "right": _mean_roll("helical", handedness=1.0),
        "left": _mean_roll("helical", handedness=-1.0),
        "planar": _mean_roll("lh-cubic"),
    }


def test_a_helix_rolls_the_fish_and_the_handedness_sets_the_sense(rolls):
    right, left = rolls["right"], rolls["left"]
    assert right < -np.radians(2.0) and left > np.radians(2.0)  # opposite senses, degrees not round-off


def test_a_planar_wave_rolls_far_less_than_a_helix(rolls):
    # paper_fish_3d is not up-down symmetric (ballast, thin fin), so a planar gait may roll a little
    assert abs(rolls["planar"]) < 0.1 * min(abs(rolls["right"]), abs(rolls["left"]))
