"""The studies of the coupled FMUs: the paper's study and scenario grids on dask.distributed.

- `coupling`: the coupled system, described once (instances, connections, records,
  the reference scenario; writes examples/wind_turbine_grid.toml)
- `paper`: the paper's study (`cargo xtask paper`): its runs, metrics, figures, summary.md
  and comparison.md
- `spec`: the study file (TOML) and its scenario grid
- `system`: the sweeps' description of the coupled system and each scenario's overrides
- `tasks`: what a worker runs (hsspfc_cosim in-process)
- `metrics`: one row of runs.parquet from a run's signals
- `sweep`: the grid on a dask cluster, resumable, into runs.parquet
- `aep`: annual energy per law and IEC 61400-1 wind class, figures, aep.md
- `bench`: scenarios/s on 1 and 2 workers, dask and package overheads, the binary

Run: `cargo xtask sweep [--quick] [--scheduler tcp://host:port] [--study file]`,
or `python -m study sweep ...` in the project's venv.
"""
