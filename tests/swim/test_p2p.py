"""The closed-loop point-to-point study on two families (the full table runs in the notebook)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from symfish.studies.p2p import BASELINE, format_table, run_p2p
from symfish.swim.control import HeadingController
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.simulate import simulate


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("p2p")
    return run_p2p(["lh-quadratic", "lh-cubic"], out, formats=("csv", "nc"), command="test p2p"), out


def test_reaches_the_target_and_writes_outputs(study):
    s, out = study
    assert s.straight_m == pytest.approx(0.482765046, abs=1e-9)
    for r in s.rows:
        assert r.arrived and 0 < r.time_s < 20
        assert 0.0 <= r.deviation_percent < 15.0
        assert r.energy_J > 0
    rows = list(csv.DictReader(open(out / "p2p.csv")))
    assert [r["family"] for r in rows] == ["lh-quadratic", "lh-cubic"]
    assert (out / "p2p.png").stat().st_size > 10_000
    assert set(s.paths) == {BASELINE, "lh-quadratic", "lh-cubic"}
    assert "lh-cubic" in format_table(s)


def test_travelling_wave_beats_the_standing_wave(study):
    s, _ = study
    for r in s.rows:
        assert r.pi_time_percent > 0  # reaches the target sooner than the oscillating sine
        assert r.pi_percent is not None


def test_positive_offset_turns_left(model):
    """Sign convention of the heading controller: δ > 0 → ψ increases."""
    ctrl = HeadingController(target_m=(0.0, 5.0), kp=4.0, ki=0.0)  # target due left
    fish = build_fish(model, "lh-quadratic", mode="torque", controller=ctrl)
    r = simulate(fish.system, wave_params(fish.model, SwimWave("lh-quadratic", tail_amplitude_L=0.1)), 3.0, dt_s=2e-3)
    assert r.delta[-1] > 0.1 and np.mean(r.heading[-50:]) > 0.3


def test_run_swim_writes_csv_and_metrics(tmp_path):
    from symfish.studies.free_swim import run_swim

    # the SPEC §6/§8 comparison swim: lh-quadratic at a 0.1 L tail amplitude (not the default wave)
    rep = run_swim(tmp_path, family="lh-quadratic", tail_amplitude_L=0.1, duration_s=6.0, formats=("csv", "nc"))
    m = rep.metrics
    assert 0.1 < m.mean_speed_m_s < 0.5 and 0.2 <= m.strouhal <= 0.4
    assert m.deviation_percent < 1.0
    lines = (tmp_path / "swim.csv").read_text().splitlines()
    assert lines[0].startswith("t_s,x_m,y_m,psi_rad,q1_rad,q2_rad")
    assert len(lines) == len(rep.result.t) + 1
    import xarray as xr

    with xr.open_dataset(tmp_path / "swim.nc", engine="scipy") as ds:
        ds = ds.load()
    assert ds["link_angle"].dims == ("time_s", "link") and ds.sizes["time_s"] == len(rep.result.t)
    assert float(ds["strouhal"]) == m.strouhal and ds["strouhal"].attrs["units"] == "1"
    assert ds["mean_speed_m_s"].attrs["units"] == "m s-1" and ds.attrs["family"] == "lh-quadratic"
    # the saved link poses put the tail tip where the simulation's own output does
    L = ds["link_length"].values[-1]
    a, x, y = (ds[k].values[:, -1] for k in ("link_angle", "link_x", "link_y"))
    tip = np.c_[x - np.cos(a) * L / 2, y - np.sin(a) * L / 2]
    assert np.abs(tip - rep.result.tip).max() < 1e-12
    assert (tmp_path / "swim.png").exists() and (tmp_path / "swim_metrics.csv").exists()


def test_p2p_netcdf_is_the_study(study):
    """p2p.nc opened with xarray: dims, coordinates, units, provenance, values equal the study's."""
    import xarray as xr

    from symfish.model import load_model

    s, out = study
    with xr.open_dataset(out / "p2p.nc", engine="scipy") as ds:
        ds = ds.load()
    fams = [BASELINE, "lh-quadratic", "lh-cubic"]
    assert list(ds["family"].values) == fams and ds.sizes["link"] == 3 and ds.sizes["joint"] == 2
    assert ds["link_x"].dims == ("family", "time_s", "link")
    assert ds["time_s"].attrs["units"] == "s" and ds["com_x"].attrs["units"] == "m"
    assert ds["joint_torque"].attrs["units"] == "N m" and ds["energy_J"].attrs["units"] == "J"
    assert ds.attrs["model_sha256"] == load_model("paper_fish").sha256
    assert ds.attrs["command"] == "test p2p" and ds.attrs["symfish_version"]
    assert (ds.attrs["target_x_m"], ds.attrs["target_y_m"]) == s.target
    for fam in fams:
        r, n = s.swims[fam], int(ds["n_samples"].sel(family=fam))
        one = ds.sel(family=fam)
        assert n == len(r.t)
        assert np.array_equal(one["com_x"].values[:n], r.com[:, 0])
        assert np.array_equal(one["joint_angle"].values[:n], r.q[:, 3:])
        assert np.isnan(one["com_x"].values[n:]).all()  # padding after the swim, documented
    for row in s.rows:
        one = ds.sel(family=row.family)
        assert float(one["path_length_m"]) == row.path_length_m
        assert float(one["time_to_target_s"]) == row.time_s and bool(one["arrived"]) == row.arrived
    assert len(ds.to_dataframe()) > 0  # pandas for free
    assert [p.name for p in s.files] == ["p2p.csv", "p2p.nc", "p2p.png", "p2p.manifest.json"]
