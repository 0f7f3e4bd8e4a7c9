"""Simulation: scenarios, integrator loops, ensembles, campaigns and storage."""
