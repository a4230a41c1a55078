"""The calibrated file's [water] edit: a replaced key takes its continuation comment lines with it."""

from __future__ import annotations

from symfish.identify.calibrated import _set_in_table


def test_a_replaced_key_drops_its_continuation_comment() -> None:
    lines = [
        "[water]",
        'terms = ["a"]                  # the first line of a comment on terms',
        "                               # its continuation (about the old value)",
        "# a comment of its own, at the left margin, stays",
        "drag_coefficient = 1.5",
        "",
        "[links]",
    ]
    out = _set_in_table(list(lines), "water", {"terms": ["b"], "form_drag_coefficient": 0.5})
    assert out == [
        "[water]",
        'terms = ["b"]',
        "# a comment of its own, at the left margin, stays",
        "drag_coefficient = 1.5",
        "form_drag_coefficient = 0.5",
        "",
        "[links]",
    ]
