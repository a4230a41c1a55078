"""A derived family takes its parent's defaults (issue 21: lh-cubic+roll defaulted to c3 = 0.01,
lh-cubic to the default wave's 0.346)."""

from __future__ import annotations

from symfish.cli import main
from symfish.swim.motion import scaled_family
from symfish.waves import DEFAULT_WAVE, family_defaults, wave_for


def test_rolled_and_scaled_lh_cubic_take_the_default_wave() -> None:
    parent = family_defaults("lh-cubic")
    assert parent["c3"] == DEFAULT_WAVE.params["c3"] == 0.346
    rolled = family_defaults("lh-cubic+roll")
    assert rolled == {**parent, "roll": 0.0}
    assert family_defaults(scaled_family("lh-cubic")) == {**parent, "gain": 1.0}
    wave = wave_for(0.45, "lh-cubic+roll")
    assert wave.params["c3"] == 0.346 and wave.params["f"] == DEFAULT_WAVE.params["f"]


def test_parent_family_of_plain_and_unknown_names() -> None:
    from symfish.waves.defaults import parent_family

    assert parent_family("lh-cubic+roll") == "lh-cubic"
    assert parent_family("lh-cubic") is None and parent_family("helical") is None
    assert parent_family("no-such+roll") is None


def test_families_command_shows_the_inherited_default(capsys) -> None:
    assert main(["families", "lh-cubic+roll"]) == 0
    out = capsys.readouterr().out
    assert "0.346" in out and "0.01 " not in out
