"""`symfish gait`: servo check printed, plots written, exit 1 on a failed check, 2 on a bad wave."""

from __future__ import annotations

import math

import pytest

from symfish.cli import main
from symfish.model import load_model

PNG = b"\x89PNG\r\n\x1a\n"
PAPER = [
    "paper_fish",
    "--wave",
    "lh-cubic",
    "--c1",
    "0.002",
    "--c2",
    "0.00835",
    "--c3",
    "0.346",
    "--f",
    "1.1",
    "--rate",
    "200",
]


def test_paper_wave_passes_and_writes_plots(tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["gait", *PAPER, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "servo check (torque-speed envelope): PASSED" in text
    assert "fit residual max" in text and "body_yaw" in text and "tail_yaw" in text
    for name in ("midline.png", "joint_angles.png", "torques.png"):
        assert (out / name).read_bytes().startswith(PNG)


def test_k_defaults_to_095_body_lengths(tmp_path, capsys):
    L = load_model("paper_fish").body_length_m
    assert main(["gait", *PAPER, "--envelope", "flat", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert f"k={2 * math.pi / (0.95 * L):.6g}" in text
    assert "servo check (flat envelope)" in text


def test_help_says_how_k_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["gait", "--help"])
    assert "0.95·L" in capsys.readouterr().out


def test_big_amplitude_fails_the_servo_check_with_exit_1(tmp_path, capsys):
    assert main(["gait", *PAPER, "--c3", "1.5", "--out", str(tmp_path)]) == 1
    text = capsys.readouterr().out
    assert "FAILED" in text and "exceeds" in text
    assert (tmp_path / "torques.png").exists()  # the plots show what failed


@pytest.mark.parametrize(
    ("option", "named"),
    [
        (["--f", "-1"], "f = -1.0"),
        (["--param", "foo=2"], "foo = 2.0: unknown parameter"),
        (["--param", "N"], "--param = 'N'"),
        (["--wave", "no-such-wave"], "'no-such-wave'"),
        (["--wave", "lh-quadratic", "--c3", "0.3"], "c3 = 0.3: unknown parameter"),
    ],
)
def test_bad_wave_parameter_is_exit_2_naming_it(tmp_path, capsys, option, named):
    assert main(["gait", *PAPER, *option, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "symfish gait:" in err and named in err.replace("\n", " ")
    assert not list(tmp_path.iterdir())


def test_other_family_with_param_option(tmp_path, capsys):
    args = [
        "gait",
        "paper_fish",
        "--wave",
        "dirichlet",
        "--param",
        "N=2",
        "--rate",
        "200",
        "--method",
        "closed-form",
        "--out",
        str(tmp_path),
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "dirichlet(c1=0.002, c2=0.00835, k=" in text and "N=2)" in text
    assert (tmp_path / "midline.png").exists()
