"""A campaign batch goes straight from the loop's arrays into one dataset: it is identical (values, dtypes,
attributes, coordinates, metrics) to the batch stacked from per-sample datasets, for every plant."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from shiftmass.simulation.campaign import assemble_batch, simulate_batch
from shiftmass.simulation.engine import simulate_sample
from shiftmass.simulation.scenario import load_scenario, with_overrides

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("example", ["quick_sphere.toml", "pid_yaw_sphere.toml", "lqr_cubesat.toml"])
def test_batch_from_arrays_is_the_batch_of_the_sample_datasets(example):
    scenario = with_overrides(load_scenario(EXAMPLES / example), {"orbit.duration_s": 300.0, "outputs.interval_s": 10.0})
    fast = simulate_batch(scenario, 2, 5)
    reference = assemble_batch([simulate_sample(scenario, index) for index in range(2, 5)], np.arange(2, 5))
    xr.testing.assert_identical(fast, reference)
    for name in reference.variables:
        assert fast[name].dtype == reference[name].dtype, name
    assert list(fast.data_vars) == list(reference.data_vars)
