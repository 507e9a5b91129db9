"""Maintenance of the drives on a bus: EDS files, profile checks, `rcm-hil drives` commands."""
