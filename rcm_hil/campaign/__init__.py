"""Campaigns: sets of lockstep runs (controllers × plant conditions, each with a seed) on the
full bench, in process, or on a Dask cluster, and their comparison report."""
