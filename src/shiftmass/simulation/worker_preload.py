"""Imported once by the forkserver that starts the local worker processes (``executors.ProcessExecutor``):
every worker forks from it with the campaign machinery imported, xarray's array-type probing done and
numba's CPU target initialised, instead of paying for all three itself (≈ 1 s per worker on an idle
machine). Nothing here computes results: workers stay pure functions of their tasks."""

from __future__ import annotations

from shiftmass.simulation.executors import _die_with_parent

_die_with_parent()  # the forkserver ends with the campaign process, even while it is still importing what follows

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from shiftmass.kernels.interpolation import cubic_evaluate, cubic_spline_coefficients  # noqa: E402
from shiftmass.simulation import campaign, engine, statistics, storage  # noqa: F401,E402 (inherited)


def _warm() -> None:
    xr.Variable(("x",), np.zeros(1)).copy(deep=True)  # xarray looks up its duck-array modules once per process
    coefficients = cubic_spline_coefficients(np.zeros((4, 1)), 1.0)  # numba: target + cached kernels loaded
    cubic_evaluate(coefficients, 0.0, 1.0, np.zeros(1, dtype=np.bool_), 0.5, np.zeros(1))


_warm()
