"""The ORE sweep as a labelled Dataset: NetCDF with dims, coordinates, units, provenance."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import xarray as xr

from symfish.infra.errors import ExportError
from symfish.infra.executor import LocalExecutor
from symfish.infra.labelled import open_result
from symfish.model import load_model
from symfish.studies.ore import SweepSpec, run_sweep
from symfish.studies.ore_result import ORESweep, combine_sweeps
from symfish.swim import metrics as M

F = np.array([0.0, 1.0, 1.6])
LAM = np.array([1.2, 2.2])
SPEC = SweepSpec(duration_s=4.0, max_duration_s=4.0, measure_s=2.0, chunk=5)  # the spec of test_ore: compiled once


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    out = tmp_path_factory.mktemp("ore")
    sweep = run_sweep(
        F, LAM, out, spec=SPEC, executor=LocalExecutor(1), formats=("csv", "nc"), command="symfish sweep --test"
    )
    return sweep, out


def test_netcdf_dims_coords_units_and_values(saved):
    sweep, out = saved
    with xr.open_dataset(out / "ore.nc", engine="scipy") as ds:
        ds = ds.load()
    assert ds["speed"].dims == ("frequency_hz", "wavelength_L")
    assert np.array_equal(ds["frequency_hz"].values, F) and np.array_equal(ds["wavelength_L"].values, LAM)
    units = {
        k: ds[k].attrs["units"]
        for k in ("speed", "mean_servo_power", "strouhal", "efficiency", "frequency_hz", "wavelength_L")
    }
    assert units == {
        "speed": "m s-1",
        "mean_servo_power": "W",
        "strouhal": "1",
        "efficiency": "1",
        "frequency_hz": "Hz",
        "wavelength_L": "body lengths",
    }
    for name, values in (
        ("speed", sweep.speed),
        ("mean_servo_power", sweep.power),
        ("strouhal", sweep.strouhal),
        ("efficiency", sweep.efficiency),
    ):
        assert np.array_equal(ds[name].values, values.T), name
    assert str(ds["family"].values) == sweep.spec.family == "lh-cubic"  # the default wave's
    assert ds.attrs["model_sha256"] == load_model("paper_fish").sha256
    assert ds.attrs["command"] == "symfish sweep --test" and ds.attrs["symfish_version"] == "0.1.0"
    assert ds.attrs["measure_s"] == 2.0


def test_metrics_are_physical(saved):
    sweep, _ = saved
    assert (sweep.strouhal[:, 0] == 0).all() and (sweep.efficiency[:, 0] == 0).all()  # f = 0: no swim
    assert (sweep.power[:, 1:] > 0).all()
    assert ((sweep.efficiency[:, 1:] > 0.5) & (sweep.efficiency[:, 1:] < 1)).all()
    L = load_model("paper_fish").body_length_m
    i, j = 1, 2
    assert sweep.efficiency[i, j] == M.lighthill_efficiency(sweep.speed[i, j], F[j], LAM[i] * L)


def test_csv_matches_and_files_are_a_set(saved):
    sweep, out = saved
    rows = list(csv.DictReader(open(out / "ore.csv")))
    assert len(rows) == F.size * LAM.size
    assert float(rows[-1]["strouhal"]) == pytest.approx(sweep.strouhal[-1, -1], rel=1e-5)
    assert [p.name for p in sweep.files] == ["ore.csv", "ore.nc", "ore_map.png", "ore_lines.png", "ore.manifest.json"]
    assert open_result(out / "ore.nc").attrs["study"] == "operating-region sweep"


def test_several_families_stack_along_family():
    spec = SweepSpec(family="lh-quadratic", params=(("c1", 0.002), ("c2", 0.00835)))
    a = ORESweep(F, LAM, np.ones((2, 3)), spec)
    b = ORESweep(F, LAM, 2 * np.ones((2, 3)), SweepSpec(family="lh-cubic"))
    ds = combine_sweeps([a, b], command="x")
    assert ds["speed"].dims == ("family", "frequency_hz", "wavelength_L")
    assert list(ds["family"].values) == ["lh-quadratic", "lh-cubic"]
    assert float(ds["speed"].sel(family="lh-cubic").max()) == 2.0


def test_reader_refuses_foreign_and_changed_files(saved, tmp_path):
    _, out = saved
    (tmp_path / "x.nc").write_bytes(b"not netcdf")
    with pytest.raises(ExportError, match="not a NetCDF"):
        open_result(tmp_path / "x.nc")
    xr.Dataset({"a": ("n", [1.0])}).to_netcdf(tmp_path / "y.nc", engine="scipy")
    with pytest.raises(ExportError, match="not a symfish result"):
        open_result(tmp_path / "y.nc")
    changed = tmp_path / "set"
    changed.mkdir()
    for name in ("ore.nc", "ore.manifest.json"):
        (changed / name).write_bytes((out / name).read_bytes())
    ds = open_result(changed / "ore.nc")
    ds.attrs["command"] = "edited"
    ds.to_netcdf(changed / "ore.nc", engine="scipy")
    with pytest.raises(ExportError, match="not the file"):
        open_result(changed / "ore.nc")
