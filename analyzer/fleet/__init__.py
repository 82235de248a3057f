"""The fleet: many captures checked as Dask tasks, findings as a Parquet dataset, one fleet page (docs/fleet.md).

Depends on the core (capture, protocol) and the checks; nothing outside this package and the `batch` command
imports it. Dask is imported only where tasks are scheduled (analyzer.fleet.run), so the task and the tables
also work without a cluster.
"""
