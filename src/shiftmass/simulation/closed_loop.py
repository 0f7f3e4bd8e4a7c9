"""Run one closed loop: schedule checks, buffers, the compiled kernel called chunk by chunk, and the output
dataset.

The compiled loop runs in chunks of about :data:`CHUNK_SECONDS` of wall time (the step count adapts to the
measured cost of the previous chunk; the results are the same bits whatever the chunking). Between chunks
Python has control: pending signal handlers run (Ctrl-C raises ``KeyboardInterrupt`` there, within a chunk
of the signal, even inside one long sample) and the hook set with :func:`set_chunk_hook` is called.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.closed_loop import compiled_loop, work_buffers
from shiftmass.models.control.sensors import PerfectSensors
from shiftmass.simulation.tracks import SplineTrack

CHUNK_SECONDS = 0.05
"""Target wall time (s) of one compiled chunk; chunks stay well below 0.2 s even on a loaded machine."""
FIRST_CHUNK_STEPS = 1024
"""Steps of a run's first chunk (then sized from the measured cost)."""
MIN_CHUNK_STEPS = 16
CHUNK_GROWTH = 8.0
"""Largest factor by which one chunk may be longer than the previous one."""

_chunk_hook: list[Callable[[], None] | None] = [None]


def set_chunk_hook(hook: Callable[[], None] | None) -> Callable[[], None] | None:
    """Call ``hook()`` (no arguments) between the compiled chunks of every run in this process, e.g. to poll a
    stop flag and raise; ``None`` removes it. Returns the previous hook. An exception raised by the hook
    ends the run and propagates to the caller of :func:`simulate`."""
    previous = _chunk_hook[0]
    _chunk_hook[0] = hook
    return previous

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
    """Decimated output rows (n_outputs, columns; NaN after a failure), status code, failure time (s), the
    plant state at the end of the run (or at the failure) and the compiled controller's state then (e.g. the
    adaptive law's estimate log; None from the Python-controller loop)."""

    times: np.ndarray
    rows: np.ndarray
    status: int
    failure_time: float
    final_state: np.ndarray
    controller_state: np.ndarray | None = None
    carry: tuple | None = None
    """What the loop holds between steps at the end of the run besides the state and the controller's state:
    (step, held command, held input, driver state, sensor state, measured state); what :func:`simulate`
    needs to go on with ``resume``."""

    @property
    def reason(self) -> str:
        return FAILURE_REASONS[self.status]


def simulate(plant, controller, driver, truth: SplineTrack, navigation: SplineTrack, y0: np.ndarray,
             schedule: Schedule, t_start: float = 0.0, chunk_steps: int | None = None, sensors=None,
             resume: RunResult | None = None) -> RunResult:
    """Integrate the closed loop from ``y0`` at ``t_start`` (s after the tracks' epoch) for the schedule.

    ``sensors`` (``models/control/sensors.py``) produce what the controller sees; None: perfect sensors (the
    controller sees the truth state).

    ``resume``: the result of a shorter run of the same sample (same plant, controller, driver, sensors and
    start, a schedule of the same steps that ended with status 0): this run goes on from where that one
    ended — its state, held command and input, controller, driver and sensor states and output rows — and
    integrates only the remaining steps. On the same tracks that gives the same bits as running the whole
    schedule at once (tests/test_resume.py); on tracks evaluated for the longer run, the steps already
    run saw the shorter run's tracks.

    The compiled loop runs in chunks of ``chunk_steps`` steps, or (default) of about
    :data:`CHUNK_SECONDS` each; the chunk hook (:func:`set_chunk_hook`) and Python's signal handlers run
    between chunks."""
    if sensors is None:
        sensors = PerfectSensors()
    run = prepare_run(plant, driver, truth, navigation, y0, schedule, t_start, sensors)
    loop = compiled_loop(plant.derivative, plant.post_step, plant.record, controller.kernel, driver.kernel,
                         sensors.kernel)
    control_p, control_state = controller.parameters(), controller.state()
    t0, dt = float(t_start), float(schedule.dt)
    fixed = chunk_steps is not None
    size = int(chunk_steps) if fixed else FIRST_CHUNK_STEPS
    if size < 1:
        raise ValueError(f"chunk_steps = {chunk_steps!r}: expected an integer ≥ 1")
    step, status = 0, 0
    if resume is not None:
        step, control_state = _resumed(run, resume, control_state, t0, dt)
    while True:
        last = min(step + size, run.n_steps)
        started = time.perf_counter()
        status, step = loop(run.y, t0, dt, step, last, run.n_steps, run.control_every, run.drive_every,
                            run.output_every, run.truth, run.nav, run.plant_p, control_p, control_state, run.drive_p,
                            run.drive_state, run.command, run.u, run.rows, run.work, run.sensor_p, run.sensor_state,
                            run.measured)
        if status != 0 or step >= run.n_steps:
            break
        if not fixed:
            elapsed = time.perf_counter() - started
            wanted = size * CHUNK_SECONDS / elapsed if elapsed > 0.0 else size * CHUNK_GROWTH
            size = int(min(max(wanted, MIN_CHUNK_STEPS), size * CHUNK_GROWTH))
        hook = _chunk_hook[0]
        if hook is not None:
            hook()
    return dataclasses.replace(run.result(schedule, status, step), controller_state=control_state,
                               carry=(step, run.command.copy(), run.u.copy(), run.drive_state.copy(),
                                      run.sensor_state.copy(), run.measured.copy()))


def _resumed(run: RunBuffers, resume: RunResult, control_state: np.ndarray, t0: float, dt: float):
    """Load the end of the shorter run ``resume`` into the buffers of ``run``; returns (first step, controller
    state). The truth channels at that step (carried from step to step in the loop) come from this run's track."""
    from shiftmass.kernels.interpolation import cubic_evaluate

    if resume.status != 0 or resume.carry is None:
        raise ValueError(f"resume: only a run that ended normally can be continued (status {resume.status})")
    step, command, u, drive_state, sensor_state, measured = resume.carry
    if step > run.n_steps or resume.rows.shape[1] != run.rows.shape[1] or resume.final_state.shape != run.y.shape:
        raise ValueError(f"resume: a run of {step} steps cannot be continued as one of {run.n_steps} steps of this "
                         "plant")
    run.y[:] = resume.final_state
    for target, value in ((run.command, command), (run.u, u), (run.drive_state, drive_state),
                          (run.sensor_state, sensor_state), (run.measured, measured)):
        target[...] = value
    run.rows[:resume.rows.shape[0]] = resume.rows
    truth = run.truth
    cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t0 + step * dt, run.work[3])
    state = np.array(resume.controller_state, dtype=float, copy=True)
    if state.shape != np.shape(control_state):
        raise ValueError(f"resume: the controller's state has shape {state.shape}, this run's {np.shape(control_state)}")
    return int(step), state


@dataclass
class RunBuffers:
    """What one closed-loop run hands the compiled loop besides the controller: the step counts of the
    schedule, the state and output arrays, the kernel tuples of the tracks, the plant, driver and sensor
    parameters and states, and the loop's work buffers (:func:`prepare_run`)."""

    n_steps: int
    control_every: int
    drive_every: int
    output_every: int
    y: np.ndarray
    command: np.ndarray
    u: np.ndarray
    rows: np.ndarray
    work: tuple
    truth: tuple
    nav: tuple
    plant_p: tuple
    drive_p: tuple
    drive_state: np.ndarray
    sensor_p: tuple
    sensor_state: np.ndarray
    measured: np.ndarray

    def result(self, schedule: Schedule, status: int, step: int) -> RunResult:
        """The run's result once the loop stopped with ``status`` at ``step``."""
        times = schedule.dt * self.output_every * np.arange(schedule.n_outputs)
        failure_time = np.nan if status == 0 else step * schedule.dt
        return RunResult(times, self.rows, int(status), failure_time, self.y)


def prepare_run(plant, driver, truth: SplineTrack, navigation: SplineTrack, y0: np.ndarray, schedule: Schedule,
                t_start: float, sensors) -> RunBuffers:
    """Check that the tracks cover the run and build its buffers (shared by :func:`simulate` and the Python
    controllers' ``simulate_python``)."""
    end = t_start + schedule.n_steps * schedule.dt
    for name, track in (("truth", truth), ("navigation", navigation)):
        if track.t0 > t_start + 1e-9 or track.end < end - 1e-9:
            raise ValueError(f"{name} track covers [{track.t0}, {track.end}] s but the run needs [{t_start}, {end}] s")
    width = sum(variable[2] for variable in plant.output_variables())
    y = np.array(y0, dtype=float)
    # a plant whose kernel reads the truth track's coefficients itself (the mesh host's database weights)
    plant_p = plant.parameters(truth) if getattr(plant, "parameters_need_truth", False) else plant.parameters()
    return RunBuffers(
        n_steps=schedule.n_steps, control_every=schedule.steps("control_period", schedule.control_period),
        drive_every=schedule.steps("drive_period", schedule.drive_period),
        output_every=schedule.steps("output_interval", schedule.output_interval), y=y,
        command=np.zeros(plant.input_size()), u=np.zeros(plant.input_size()),
        rows=np.full((schedule.n_outputs, width), np.nan),
        work=work_buffers(y.shape[0], truth.coefficients.shape[1], navigation.coefficients.shape[1]),
        truth=truth.as_kernel_tuple(), nav=navigation.as_kernel_tuple(), plant_p=plant_p,
        drive_p=driver.parameters(plant.first_travel_index), drive_state=driver.state(),
        sensor_p=sensors.parameters(plant.first_travel_index, getattr(plant, "extra_states", 0)),
        sensor_state=sensors.state(), measured=y.copy())


OUTPUT_AXES = ("roll", "pitch", "yaw")
"""Coordinate ``axis`` of the recorded three-axis outputs (Euler angles, rates, torques)."""


def output_arrays(plant, result: RunResult) -> dict[str, np.ndarray]:
    """The run's recorded outputs {name: (time, width) view of ``result.rows``} (``plant.output_variables``),
    without building a dataset."""
    arrays, column = {}, 0
    for name, _, width, _ in plant.output_variables():
        arrays[name] = result.rows[:, column:column + width]
        column += width
    return arrays


def result_dataset(plant, result: RunResult) -> xr.Dataset:
    """The run as an xarray Dataset: dims time × (axis | mass), status attrs."""
    import xarray as xr

    names = [mass.name for mass in plant.system.masses]
    arrays = output_arrays(plant, result)
    data = {name: xr.Variable(("time", dim), arrays[name], attrs) for name, dim, _, attrs in plant.output_variables()}
    return xr.Dataset(
        data,
        coords={"time": ("time", result.times, {"units": "s", "long_name": "time since the start of the run"}),
                "axis": list(OUTPUT_AXES), "mass": names},
        attrs={"status": result.status, "reason": result.reason, "failure_time": result.failure_time},
    )
