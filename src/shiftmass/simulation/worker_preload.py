"""Imported once by the forkserver that starts the local worker processes (``executors.ProcessExecutor``):
every worker forks from it with the campaign machinery imported, xarray's array-type probing done and
numba's CPU target initialised, instead of paying for all three itself (≈ 1 s per worker on an idle
machine). Nothing here computes results: workers stay pure functions of their tasks."""

from __future__ import annotations

import numpy as np
import xarray as xr

from shiftmass.kernels.interpolation import cubic_evaluate, cubic_spline_coefficients
from shiftmass.simulation import campaign, engine, statistics, storage  # noqa: F401 (imported to be inherited)


def _warm() -> None:
    xr.Variable(("x",), np.zeros(1)).copy(deep=True)  # xarray looks up its duck-array modules once per process
    coefficients = cubic_spline_coefficients(np.zeros((4, 1)), 1.0)  # numba: target + cached kernels loaded
    cubic_evaluate(coefficients, 0.0, 1.0, np.zeros(1, dtype=np.bool_), 0.5, np.zeros(1))


_warm()
