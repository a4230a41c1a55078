"""Operating-region sweeps: batched, local processes and Dask give the same numbers."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.infra.executor import LocalExecutor
from symfish.studies.ore import SweepSpec, run_sweep
from tests.helpers.clusters import local_cluster

F = np.array([0.0, 0.8, 1.6, 2.4])
LAM = np.array([1.2, 1.7, 2.2])
SPEC = SweepSpec(duration_s=4.0, max_duration_s=4.0, measure_s=2.0, chunk=5)


@pytest.fixture(scope="module")
def inline():
    return run_sweep(F, LAM, spec=SPEC, executor=LocalExecutor(1))


def test_sweep_shape_and_physics(inline, tmp_path):
    assert inline.speed.shape == (3, 4)
    assert np.isfinite(inline.speed).all()
    assert (inline.speed[:, 0] < 0.01).all()  # no beat, no speed
    assert (np.diff(inline.speed[:, :3], axis=1) > 0).all()  # faster with TBF below saturation
    f, lam, u = inline.peak()
    assert u == inline.speed.max() and f in F and lam in LAM


def test_local_processes_equal_inline(inline, tmp_path):
    par = run_sweep(F, LAM, tmp_path, spec=SPEC, executor=LocalExecutor(2))
    assert np.array_equal(par.speed, inline.speed)
    assert (tmp_path / "ore.csv").exists() and (tmp_path / "ore_map.png").exists()
    assert (tmp_path / "ore_lines.png").exists()


def test_dask_local_cluster_equals_local(inline):
    distributed = pytest.importorskip("distributed")
    with local_cluster(distributed, n_workers=2, threads_per_worker=1, processes=True) as cluster:
        d = run_sweep(F, LAM, spec=SPEC, scheduler=cluster.scheduler_address)
    assert np.allclose(d.speed, inline.speed, rtol=0, atol=1e-12)
