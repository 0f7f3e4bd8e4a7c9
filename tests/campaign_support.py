"""Shared helpers of the campaign, executor and storage tests: small real scenarios and exact comparisons."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import xarray as xr

from shiftmass.simulation.scenario import load_scenario, with_overrides

REPO = Path(__file__).resolve().parents[1]
QUICK_SCENARIO = REPO / "examples" / "quick_sphere.toml"


def quick_scenario(samples: int, batch_size: int, **overrides):
    """The shipped one-orbit smoke-test scenario with ``samples`` samples in batches of ``batch_size``."""
    settings = {"campaign.samples": samples, "campaign.batch_size": batch_size, **overrides}
    return with_overrides(load_scenario(QUICK_SCENARIO), settings)


def write_scenario(scenario, folder: Path, name: str = "scenario.toml") -> Path:
    """``scenario`` as a TOML file (its resolved form)."""
    path = Path(folder) / name
    path.write_text(scenario.to_toml())
    return path


def assert_bit_identical(expected: xr.Dataset, actual: xr.Dataset) -> None:
    """Same variables, coordinates and attributes, and the same bytes in every numeric array."""
    expected, actual = expected.load(), actual.load()
    xr.testing.assert_identical(expected, actual)
    for name in expected.variables:
        left, right = np.asarray(expected[name].values), np.asarray(actual[name].values)
        if left.dtype.kind in "fiub":
            assert left.dtype == right.dtype and left.tobytes() == right.tobytes(), name


def shiftmass_command(*arguments: str) -> list[str]:
    """Command line running the ``shiftmass`` CLI with this interpreter."""
    return [sys.executable, "-m", "shiftmass.cli.main", *arguments]


def descendants(pid: int) -> list[int]:
    """PIDs of every live process below ``pid`` (psutil's recursive children; [] once ``pid`` is gone)."""
    try:
        return [child.pid for child in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def wait_until(condition, timeout: float, period: float = 0.005) -> bool:
    """Poll ``condition()`` until true (returns True) or ``timeout`` s pass (returns False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period)
    return condition()


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = Path(f"/proc/{pid}/stat")
    return not (status.is_file() and status.read_text().split(") ")[-1].startswith("Z"))


def kill_when(process: subprocess.Popen, condition, timeout: float) -> None:
    """SIGKILL ``process`` as soon as ``condition()`` holds (fails if it never does)."""
    assert wait_until(condition, timeout), "condition never met before the timeout"
    os.kill(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
