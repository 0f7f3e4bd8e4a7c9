"""Run one closed loop: schedule checks, buffers, the compiled kernel call, and the output dataset."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from shiftmass.kernels.closed_loop import run_closed_loop
from shiftmass.simulation.tracks import SplineTrack

FAILURE_REASONS = {0: "", 1: "non-finite state", 2: "left the valid envelope (rate or travel limit)"}


@dataclass(frozen=True)
class Schedule:
    """Integrator step ``dt`` (s), run ``duration`` (s) and the periods (s) of the controller, the mass driver
    and the outputs; every period must be a whole multiple of ``dt``. The run covers ⌈duration / dt⌉ steps
    (a duration given in orbits is rarely a multiple of dt)."""

    dt: float
    duration: float
    control_period: float
    drive_period: float
    output_interval: float

    def steps(self, name: str, period: float) -> int:
        ratio = period / self.dt
        count = int(round(ratio))
        if count < 1 or abs(ratio - count) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"{name} = {period!r} s must be a whole multiple (≥ 1) of dt = {self.dt!r} s")
        return count

    @property
    def n_steps(self) -> int:
        ratio = self.duration / self.dt
        nearest = round(ratio)
        steps = nearest if abs(ratio - nearest) <= 1e-9 * max(1.0, ratio) else math.ceil(ratio)
        if steps < 1:
            raise ValueError(f"duration = {self.duration!r} s must be ≥ dt = {self.dt!r} s")
        return int(steps)

    @property
    def n_outputs(self) -> int:
        return self.n_steps // self.steps("output_interval", self.output_interval) + 1


@dataclass(frozen=True)
class RunResult:
    """Decimated output rows (n_outputs, columns; NaN after a failure), status code, failure time (s) and
    the plant state at the end of the run (or at the failure)."""

    times: np.ndarray
    rows: np.ndarray
    status: int
    failure_time: float
    final_state: np.ndarray

    @property
    def reason(self) -> str:
        return FAILURE_REASONS[self.status]


def simulate(plant, controller, driver, truth: SplineTrack, navigation: SplineTrack, y0: np.ndarray,
             schedule: Schedule, t_start: float = 0.0) -> RunResult:
    """Integrate the closed loop from ``y0`` at ``t_start`` (s after the tracks' epoch) for the schedule."""
    end = t_start + schedule.n_steps * schedule.dt
    for name, track in (("truth", truth), ("navigation", navigation)):
        if track.t0 > t_start + 1e-9 or track.end < end - 1e-9:
            raise ValueError(f"{name} track covers [{track.t0}, {track.end}] s but the run needs [{t_start}, {end}] s")
    n_steps = schedule.n_steps
    control_every = schedule.steps("control_period", schedule.control_period)
    drive_every = schedule.steps("drive_period", schedule.drive_period)
    output_every = schedule.steps("output_interval", schedule.output_interval)
    width = sum(variable[2] for variable in plant.output_variables())
    rows = np.full((schedule.n_outputs, width), np.nan)
    y = np.array(y0, dtype=float)
    command = np.zeros(plant.input_size())
    u = np.zeros(plant.input_size())
    status, step = run_closed_loop(
        plant.derivative, plant.post_step, plant.record, controller.kernel, driver.kernel,
        y, float(t_start), float(schedule.dt), n_steps, control_every, drive_every, output_every,
        truth.as_kernel_tuple(), navigation.as_kernel_tuple(), plant.parameters(), controller.parameters(),
        controller.state(), driver.parameters(plant.first_travel_index), driver.state(), command, u, rows)
    times = schedule.dt * output_every * np.arange(schedule.n_outputs)
    failure_time = np.nan if status == 0 else step * schedule.dt
    return RunResult(times, rows, int(status), failure_time, y)


def result_dataset(plant, result: RunResult) -> xr.Dataset:
    """The run as an xarray Dataset: dims time × (axis | mass), status attrs."""
    names = [mass.name for mass in plant.system.masses]
    data = {}
    column = 0
    for name, dim, width, attrs in plant.output_variables():
        data[name] = xr.Variable(("time", dim), result.rows[:, column:column + width], attrs)
        column += width
    return xr.Dataset(
        data,
        coords={"time": ("time", result.times, {"units": "s", "long_name": "time since the start of the run"}),
                "axis": ["roll", "pitch", "yaw"], "mass": names},
        attrs={"status": result.status, "reason": result.reason, "failure_time": result.failure_time},
    )
