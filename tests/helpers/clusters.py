"""Local Dask clusters for the executor tests."""

from __future__ import annotations


def local_cluster(distributed, **options):  # noqa: ANN001, ANN003, ANN201 - the module, LocalCluster's options
    """``distributed.LocalCluster(**options)`` whose scheduler serves no dashboard and its HTTP on a
    free loopback port: with ``dashboard_address=None`` it still binds 8787 and warns ("Port 8787 is
    already in use") when a test beside it, in another xdist worker, holds that port."""
    return distributed.LocalCluster(dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": False}, **options)
