"""Many seeds: ``expnet sweep`` on Dask, the statistics over seeds, and their report."""
