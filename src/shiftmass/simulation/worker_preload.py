"""Imported once by the forkserver that starts the local worker processes (``executors.ProcessExecutor``):
every worker forks from it with the batch machinery imported
and numba's CPU target initialised, instead of paying for them itself (≈ 1 s per worker on an idle machine).
Workers build and write their batches as plain arrays (``batches.py``), so neither the server nor a worker
imports xarray, pandas or Dask, and the server is ready sooner. Nothing here computes results: workers stay pure
functions of their tasks."""

from __future__ import annotations

from shiftmass.simulation.executors import _die_with_parent

_die_with_parent()  # the forkserver ends with the campaign process, even while it is still importing what follows

import numpy as np  # noqa: E402

from shiftmass.kernels.interpolation import cubic_evaluate, cubic_spline_coefficients  # noqa: E402
from shiftmass.simulation import batches, engine, storage  # noqa: F401,E402 (inherited; no xarray: batches.py)


def _warm() -> None:
    coefficients = cubic_spline_coefficients(np.zeros((4, 1)), 1.0)  # numba: target + cached kernels loaded
    cubic_evaluate(coefficients, 0.0, 1.0, np.zeros(1, dtype=np.bool_), 0.5, np.zeros(1))


_warm()
