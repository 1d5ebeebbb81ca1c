"""Studies at scale: scenario grids of the coupled FMUs on dask.distributed.

- `spec`: the study file (TOML) and its scenario grid
- `system`: the coupled system's description and each scenario's overrides
- `tasks`: what a worker runs (hsspfc_cosim in-process)
- `metrics`: one row of runs.parquet from a run's signals
- `sweep`: the grid on a dask cluster, resumable, into runs.parquet
- `aep`: annual energy per law and IEC 61400-1 wind class, figures, aep.md
- `bench`: scenarios/s on 1 and 2 workers, dask and package overheads, the binary

Run: `cargo xtask sweep [--quick] [--scheduler tcp://host:port] [--study file]`,
or `python -m study sweep ...` in the project's venv.
"""
