"""``--markers`` takes several files after one flag (the README's form) and repeated flags (issue 21)."""

from __future__ import annotations

import pytest

from symfish.cli import build_parser


@pytest.mark.parametrize("verb", ["identify", "predict"])
@pytest.mark.parametrize(
    "markers",
    [
        ["--markers", "A.csv", "B.csv"],
        ["--markers", "A.csv", "--markers", "B.csv"],
        ["--markers", "A.csv", "B.csv", "--markers", "C.csv"],
    ],
)
def test_markers_one_flag_several_files_or_repeated(verb: str, markers: list[str]) -> None:
    extra = ["--out", "dir"] if verb == "identify" else []
    args = build_parser().parse_args([verb, "srl_tendon_fish", *markers, "--fps", "60", *extra])
    assert args.markers == [m for m in markers if m != "--markers"]
