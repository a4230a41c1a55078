"""Local Dask clusters for the executor tests."""

from __future__ import annotations

#: the scheduler's HTTP server on a free port of the loopback: with ``dashboard_address=None`` it
#: still binds 8787 and warns ("Port 8787 is already in use") when a test beside it, in another
#: xdist worker, holds that port with a cluster of its own
NO_FIXED_PORT = "127.0.0.1:0"
