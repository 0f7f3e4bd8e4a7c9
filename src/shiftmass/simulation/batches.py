"""Campaign batches as plain arrays: what a worker computes and writes, without importing xarray.

A batch is samples ``start … stop − 1`` of a scenario: the loop's output rows stacked along ``sample``
(trajectories over time × axis | mass), the per-sample status, reason and failure time, the dispersion
draws (``draw_*``: scalars, or vectors with a ``<name>_component`` dimension) and the per-sample metrics
(``metrics.metric_arrays``). :class:`BatchArrays` holds them as ``{name: (dims, values, attrs)}``; its
:meth:`~BatchArrays.to_dataset` is the ``xr.Dataset`` of ``campaign.assemble_batch`` to the bit, and
:meth:`~BatchArrays.netcdf_image` its netCDF file (``storage.netcdf_image_of``). A worker process therefore
never imports xarray or pandas (≈ 0.5 s of every worker's start on the development machine).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiftmass.simulation.metrics import DEFAULT_STABILISATION_THRESHOLD, METRIC_COMPONENT, metric_arrays

PER_SAMPLE_ATTRS = {"status": np.int64, "reason": object, "failure_time": np.float64}
DRAW_PREFIX = "draw_"

_prepared: dict[str, object] = {}  # per process: "context" → the engine context of the last scenario run here


@dataclass(frozen=True)
class BatchArrays:
    """A batch: ``variables`` {name: (dims, values, attrs)} (data variables, in file order) and ``coords``
    {name: (values, attrs)} (the dimension coordinates sample, time, axis, mass)."""

    variables: dict
    coords: dict

    @property
    def sizes(self) -> dict:
        sizes = {name: len(values) for name, (values, _) in self.coords.items()}
        for dims, values, _ in self.variables.values():
            sizes.update(zip(dims, np.shape(values)))
        return sizes

    def to_dataset(self):
        """The batch as an ``xr.Dataset``."""
        import xarray as xr

        from shiftmass.simulation.storage import without_dask_probes

        with without_dask_probes():  # NumPy data only: no need for xarray to import Dask to check
            data = xr.Dataset({name: xr.Variable(dims, values, dict(attrs))
                               for name, (dims, values, attrs) in self.variables.items()},
                              coords={name: xr.Variable((name,), values, dict(attrs))
                                      for name, (values, attrs) in self.coords.items()})
        return data

    def netcdf_image(self) -> bytes:
        """The batch's netCDF-4 file as bytes (the file ``to_dataset().to_netcdf(engine="h5netcdf")`` would be)."""
        from shiftmass.simulation.storage import netcdf_image_of

        entries = {name: ((name,), values, attrs) for name, (values, attrs) in self.coords.items()}
        entries.update(self.variables)
        return netcdf_image_of(entries)


def batch_arrays(trajectories: dict, per_sample: dict, draws: dict, indices: np.ndarray, coords: dict,
                 stabilisation_threshold: float) -> BatchArrays:
    """The batch of ``trajectories`` {name: (dims, stacked values, attrs)}, the per-sample attributes and draws
    ({name: one value per sample}), coordinates {name: (values, attrs)} (time, axis, mass; ``sample`` is
    ``indices``), and the per-sample metrics."""
    variables = {name: (tuple(dims), np.asarray(values), dict(attrs)) for name, (dims, values, attrs)
                 in trajectories.items()}
    for name, dtype in PER_SAMPLE_ATTRS.items():
        variables[name] = (("sample",), np.array(per_sample[name], dtype=dtype), {})
    for name in sorted(draws):
        values = np.array([np.asarray(value, dtype=np.float64) for value in draws[name]])
        variables[name] = (("sample",) + tuple(f"{name}_component" for _ in values.shape[1:2]), values, {})
    coordinates = {"sample": (np.asarray(indices, dtype=np.int64), {})}
    coordinates.update({name: (np.asarray(values), dict(attrs)) for name, (values, attrs) in coords.items()})
    metrics = metric_arrays(coordinates["time"][0], variables["euler"][1], variables["travel"][1],
                            variables["actuator_torque"][1], variables["status"][1], stabilisation_threshold,
                            {name: variables[name][2] for name in ("euler", "travel", "actuator_torque")})
    for name, (values, attrs) in metrics.items():
        component = METRIC_COMPONENT.get(name)
        variables[name] = (("sample",) + ((component,) if component else ()), values, attrs)
    return BatchArrays(variables, coordinates)


def trajectory_coords(times: np.ndarray, mass_names: list[str]) -> dict:
    """Coordinates (values, attrs) of a run's output, as :func:`closed_loop.result_dataset` sets them."""
    from shiftmass.simulation.closed_loop import OUTPUT_AXES

    return {"time": (times, {"units": "s", "long_name": "time since the start of the run"}),
            "axis": (np.array(OUTPUT_AXES), {}), "mass": (np.array(mass_names), {})}


def simulate_batch_arrays(scenario, start: int, stop: int,
                          stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> BatchArrays:
    """Samples ``start … stop − 1`` of ``scenario`` as one :class:`BatchArrays` (trajectories and metrics).

    Pure: the result depends on the arguments only. The engine's per-scenario context is prepared once
    per process and reused by the following batches of the same scenario (each task brings its own
    unpickled copy of the scenario; the context recognises equal copies by their hash). The loop's output
    arrays go straight into the batch (no dataset per sample); the batch is the one
    ``campaign.assemble_batch`` makes of the samples' datasets, to the bit.
    """
    from shiftmass.simulation.engine import draw_record, estimate_variables, prepare, run_sample

    context = _prepared.get("context")
    if context is None or not context.serves(scenario):
        context = _prepared["context"] = prepare(scenario)
    runs = [run_sample(scenario, index, context=context) for index in range(start, stop)]
    plant = runs[0][0].plant
    first = runs[0][1]
    for _, result in runs[1:]:
        if not np.array_equal(result.times, first.times):
            raise ValueError("samples of one scenario must share the output times")
    rows = np.stack([result.rows for _, result in runs])
    trajectories, column = {}, 0
    for name, dim, width, attrs in plant.output_variables():
        trajectories[name] = (("sample", "time", dim), rows[:, :, column:column + width], attrs)
        column += width
    estimates = [estimate_variables(scenario, run, result) for run, result in runs]  # the adaptive law's
    for name, (dims, _, attrs) in estimates[0].items():
        trajectories[name] = (("sample",) + dims, np.stack([e[name][1] for e in estimates]), attrs)
    per_sample = {"status": [r.status for _, r in runs], "reason": [r.reason for _, r in runs],
                  "failure_time": [r.failure_time for _, r in runs]}
    draws = [draw_record(scenario, run.draw) for run, _ in runs]
    coords = trajectory_coords(first.times, [mass.name for mass in plant.system.masses])
    return batch_arrays(trajectories, per_sample, {name: [d[name] for d in draws] for name in draws[0]},
                        np.arange(start, stop), coords, stabilisation_threshold)


def simulate_batch(scenario, start: int, stop: int, stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD):
    """:func:`simulate_batch_arrays` as an ``xr.Dataset`` (dims sample × time × axis | mass, plus the metrics)."""
    return simulate_batch_arrays(scenario, start, stop, stabilisation_threshold).to_dataset()


def simulate_batch_to_file(scenario, start: int, stop: int, stabilisation_threshold: float, root: str,
                           number: int) -> tuple[int, dict]:
    """:func:`simulate_batch_arrays`, written by the worker itself as batch ``number`` of the campaign directory
    ``root`` (atomically, so a retried task just replaces the file by the same bytes, and only while the
    directory holds this scenario's campaign); returns the number of samples and the file's checksum (the
    caller commits it in the manifest). Used when the workers see the campaign directory: the results then
    never travel back, and the worker never imports xarray."""
    from shiftmass.simulation.scenario import scenario_hash
    from shiftmass.simulation.storage import CampaignStore, batch_checksum, prefetch_writer

    prefetch_writer()
    batch = simulate_batch_arrays(scenario, start, stop, stabilisation_threshold)
    path = CampaignStore(Path(root)).write_batch(number, batch, scenario_hash(scenario))
    return batch.sizes["sample"], batch_checksum(path)
