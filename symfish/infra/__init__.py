"""Infrastructure every stage shares, none of it physics.

- :mod:`~symfish.infra.errors` — the one exception hierarchy (:class:`SymfishError`);
- :mod:`~symfish.infra.guard` — the guard every file reader goes through;
- :mod:`~symfish.infra.atomic` and :mod:`~symfish.infra.fileset` — files written whole, and sets of them;
- :mod:`~symfish.infra.caches` — the process's bounded memo caches;
- :mod:`~symfish.infra.executor` — where batched work runs (local cores or Dask);
- :mod:`~symfish.infra.labelled` — xarray results with units, saved as NetCDF;
- :mod:`~symfish.infra.plots` — the shared matplotlib setup (Agg, PNG);
- :mod:`~symfish.infra.lazy` — lazy package exports and the warn-once aliases of moved modules.

Nothing here imports a symfish module outside this package.
"""

__all__ = ("errors", "guard", "atomic", "fileset", "caches", "executor", "labelled", "plots", "lazy", "moved")
