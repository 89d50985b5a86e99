"""Running a benchmark: run specifications, the runner, the journal, sensing runs and the Dask cluster."""
