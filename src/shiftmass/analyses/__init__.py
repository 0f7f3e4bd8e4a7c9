"""Analyses: one module per study or figure of the paper (each writes PNG + netCDF)."""
