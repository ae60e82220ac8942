"""Parameter sweeps (`climb sweep`): a base scenario, axes over its keys, every point planned on Dask.

`spec` reads a sweep file and expands it into points, `point` plans and verifies one point into a row,
`store` keeps the rows as Parquet files under the output directory, `cluster` runs the local Dask cluster
in a process of its own, `run` plans the points on a Dask cluster, `sweep_map` draws the map of a sweep's
table (with `viz`'s palette). Only `cluster` and `run` import dask, and only the sweep command imports them.
"""
