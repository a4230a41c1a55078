"""`symfish swim`, `p2p`, `sweep`: small runs write their CSV and plots; bad options are exit 2."""

from __future__ import annotations

import csv

import pytest

from symfish.cli import main
from tests.helpers.clusters import local_cluster

PNG = b"\x89PNG\r\n\x1a\n"


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_swim_prints_metrics_and_writes_files(tmp_path, capsys):
    out = tmp_path / "swim"
    assert main(["swim", "--duration", "2", "--dt", "0.002", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "mean_speed_m_s" in text and "strouhal" in text and str(out / "swim.png") in text
    rows = _rows(out / "swim.csv")
    assert rows[0][:4] == ["t_s", "x_m", "y_m", "psi_rad"] and len(rows) > 100
    assert dict(_rows(out / "swim_metrics.csv"))["mean_speed_m_s"]
    assert (out / "swim.png").read_bytes().startswith(PNG)


def test_swim_unknown_family_is_exit_2(tmp_path, capsys):
    assert main(["swim", "--wave", "no-such-wave", "--out", str(tmp_path)]) == 2
    assert "no-such-wave" in capsys.readouterr().err


def test_p2p_table_and_files(tmp_path, capsys):
    out = tmp_path / "p2p"
    args = ["p2p", "--families", "lh-cubic", "--max-time", "3", "--dt", "0.004", "--out", str(out)]
    assert main(args) == 0
    captured = capsys.readouterr()
    text = captured.out
    assert "Ignoring fixed" not in captured.err  # the plot's limits and aspect agree (no matplotlib chatter)
    assert "family" in text and "lh-cubic" in text and str(out / "p2p.csv") in text
    rows = _rows(out / "p2p.csv")
    assert rows[0][:3] == ["family", "arrived", "time_s"]
    assert [r[0] for r in rows[1:]] == ["lh-cubic"]
    assert (out / "p2p.png").read_bytes().startswith(PNG)


def test_p2p_unknown_family_fails_before_swimming(tmp_path, capsys):
    assert main(["p2p", "--families", "lh-cubic,nope", "--out", str(tmp_path / "p")]) == 2
    assert "'nope'" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_sweep_grid_and_files(tmp_path, capsys):
    out = tmp_path / "ore"
    args = [
        "sweep",
        "--grid",
        "3x2",
        "--f-range",
        "0.5:1.5",
        "--duration",
        "2",
        "--measure",
        "1",
        "--max-duration",
        "4",
        "--wavelength-range",
        "1.2:2.2",
        "--workers",
        "1",
        "--out",
        str(out),
        "--format",
        "both",
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "6 swims of 2–4 s" in text and "peak (steady cells):" in text and str(out / "ore.nc") in text
    assert "0 steady, 6 not steady within 4 s (hatched), 0 at f = 0 (no beats)" in text
    rows = _rows(out / "ore.csv")
    assert (
        rows[0]
        == [
            "f_hz",
            "wavelength_L",
            "speed_m_s",
            "mean_servo_power_W",
            "strouhal",
            "efficiency",
            "status",
            "servo_saturated",
            "swim_s",
        ]
        and len(rows) == 7
    )
    assert {r[6] for r in rows[1:]} == {"not steady"} and {r[8] for r in rows[1:]} == {"4"}
    import xarray as xr

    with xr.open_dataset(out / "ore.nc", engine="scipy") as ds:
        assert ds.sizes == {"frequency_hz": 3, "wavelength_L": 2}
        assert ds.attrs["command"] == "symfish " + " ".join(args)
    assert {float(r[0]) for r in rows[1:]} == {0.5, 1.0, 1.5}
    assert {float(r[1]) for r in rows[1:]} == {1.2, 2.2}
    for name in ("ore_map.png", "ore_lines.png"):
        assert (out / name).read_bytes().startswith(PNG)


def test_sweep_a_6dof_fish(tmp_path, capsys):
    """Issue 13 item 6: the sweep takes a 6-DOF model; speeds are finite and forward in the top view."""
    out = tmp_path / "ore3d"
    args = [
        "sweep",
        "paper_fish_3d",
        "--grid",
        "2x1",
        "--f-range",
        "1:2",
        "--duration",
        "2",
        "--measure",
        "1",
        "--max-duration",
        "2",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    assert "2 swims of 2 s" in capsys.readouterr().out
    rows = _rows(out / "ore.csv")
    speeds = [float(r[2]) for r in rows[1:]]
    assert len(speeds) == 2 and all(0.01 < v < 1.0 for v in speeds) and speeds[1] > speeds[0]  # faster at 2 Hz


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--grid", "50"], "is not NFxNL"),
        (["--f-range", "2:1"], "LO must not exceed HI"),
        (["--amplitude", "-1"], "a tail amplitude must be in"),
    ],
)
def test_sweep_bad_option_is_an_argparse_error(tmp_path, capsys, option, message):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", *option, "--out", str(tmp_path)])
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_sweep_measuring_window_longer_than_the_swim(tmp_path, capsys):
    assert main(["sweep", "--duration", "2", "--measure", "3", "--out", str(tmp_path)]) == 2
    assert "--measure = 3.0" in capsys.readouterr().err


def test_unreachable_scheduler_is_a_clear_error(tmp_path, monkeypatch, capsys):
    distributed = pytest.importorskip("distributed")

    def refuse(address, timeout):  # what Client does after its connect timeout, without the wait
        raise OSError(f"Timed out trying to connect to {address} after {timeout} s")

    monkeypatch.setattr(distributed, "Client", refuse)
    args = [
        "sweep",
        "--grid",
        "2x2",
        "--duration",
        "2",
        "--measure",
        "1",
        "--max-duration",
        "2",
        "--scheduler",
        "tcp://127.0.0.1:9",
        "--out",
        str(tmp_path),
    ]
    assert main(args) == 2
    assert "tcp://127.0.0.1:9" in capsys.readouterr().err


def test_sweep_on_a_dask_cluster(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with local_cluster(distributed, n_workers=1, threads_per_worker=1, processes=False) as cluster:
        args = [
            "sweep",
            "--grid",
            "2x2",
            "--duration",
            "2",
            "--measure",
            "1",
            "--max-duration",
            "2",
            "--scheduler",
            cluster.scheduler_address,
            "--out",
            str(tmp_path),
        ]
        assert main(args) == 0
    assert "DaskExecutor" in capsys.readouterr().out
    assert len(_rows(tmp_path / "ore.csv")) == 5


def test_p2p_3d_point_on_a_planar_fish_is_refused(tmp_path, capsys):
    assert main(["p2p", "--families", "lh-cubic", "--target", "0.9,0.3,-0.2", "--out", str(tmp_path / "p")]) == 2
    assert "planar fish swims in the plane" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_p2p_point_needs_two_or_three_numbers(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["p2p", "--target", "1,2,3,4", "--out", str(tmp_path / "p")])
    assert exc.value.code == 2 and "X,Y or X,Y,Z" in capsys.readouterr().err


def test_p2p_and_swim_on_a_6dof_fish(tmp_path, capsys):
    out = tmp_path / "p2p3d"
    args = [
        "p2p",
        "--model",
        "paper_fish_3d",
        "--families",
        "lh-cubic",
        "--start",
        "0,0,0",
        "--target",
        "0,1.5,-0.2",
        "--max-time",
        "12",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "(0.0, 0.0, 0.0) → (0.0, 1.5, -0.2) m" in text and "lh-cubic                 y" in text
    assert (out / "p2p.png").read_bytes().startswith(PNG)
    out = tmp_path / "swim3d"
    assert main(["swim", "--model", "paper_fish_3d", "--duration", "2", "--max-duration", "2", "--out", str(out)]) == 0
    rows = _rows(out / "swim.csv")
    assert rows[0][:7] == ["t_s", "x_m", "y_m", "z_m", "psi_rad", "theta_rad", "phi_rad"]
    assert rows[0][-6:] == ["com_x_m", "com_y_m", "com_z_m", "tip_x_m", "tip_y_m", "tip_z_m"]
    assert (out / "swim.png").read_bytes().startswith(PNG)
