"""Where batches run: local worker processes, a Dask cluster, or this process."""
