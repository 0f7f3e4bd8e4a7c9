"""Controllers written in Python: a function with the signature of a compiled controller kernel,
``function(t, y, nav, parameters, state, command)``, called at the controller rate with the same measured
plant state (the sensors' output; the truth with perfect sensors), navigation channels ``nav = [r, v, B]`` (ECI) and time that a
compiled controller gets; it writes ``command`` in place (mass position references and actuator commands,
the layout of the plant's input) and may keep anything in ``state``.

The compiled loop runs in chunks that end at the controller steps, with a controller slot that holds the
command (``kernels/plugins/held_command.py``); between chunks the navigation channels are interpolated at
the step's time and the Python function is called. The steps, the order of record → controller → driver
within a step and the zero-order hold are those of the compiled controller, so a Python port of a kernel
gives the same trajectory (to rounding; ``tests/test_python_controller.py``). Porting back: decorate the
function with ``numba.njit`` (numbers, tuples and arrays only in ``parameters``) and give an object with
``kernel``, ``parameters()`` and ``state()`` to ``closed_loop.simulate``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from shiftmass.kernels.closed_loop import compiled_loop, cubic_evaluate, work_buffers
from shiftmass.kernels.plugins import held_command
from shiftmass.models.control.sensors import PerfectSensors
from shiftmass.simulation.closed_loop import RunResult, Schedule
from shiftmass.simulation.python_function import load_function  # noqa: F401 (part of this module's API)
from shiftmass.simulation.tracks import SplineTrack


@dataclass(frozen=True)
class PythonController:
    """A controller function (see the module docstring), its ``parameters`` (any Python object) and the
    initial ``initial_state`` array."""

    function: Callable
    parameters_value: object = None
    initial_state: np.ndarray = field(default_factory=lambda: np.zeros(0))

    kernel = staticmethod(held_command.step)
    environment_channels = frozenset({"magnetic_field"})
    """A Python controller may read the magnetometer: the IGRF field is always in its navigation channels."""

    def parameters(self) -> tuple:
        return ()

    def state(self) -> np.ndarray:
        return np.array(self.initial_state, dtype=float)


def simulate_python(plant, controller: PythonController, driver, truth: SplineTrack, navigation: SplineTrack,
                    y0: np.ndarray, schedule: Schedule, t_start: float = 0.0, sensors=None) -> RunResult:
    """``closed_loop.simulate`` with the controller in Python: compiled chunks from one controller step to
    the next; in between the sensors (``sensors``, None: perfect) and then the Python function run, as the
    sensor and controller slots of the compiled loop would."""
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
    if sensors is None:
        sensors = PerfectSensors()
    loop = compiled_loop(plant.derivative, plant.post_step, plant.record, controller.kernel, driver.kernel,
                         held_command.measurement)
    sensor_p, sensor_state, measured = sensors.parameters(plant.first_travel_index), sensors.state(), y.copy()
    truth_tuple, nav_tuple = truth.as_kernel_tuple(), navigation.as_kernel_tuple()
    plant_p, held_p, held_state = plant.parameters(), controller.parameters(), np.zeros(0)
    drive_p, drive_state = driver.parameters(plant.first_travel_index), driver.state()
    work = work_buffers(y.shape[0], truth.coefficients.shape[1], navigation.coefficients.shape[1])
    function, parameters, state = controller.function, controller.parameters_value, controller.state()
    nav = np.zeros(navigation.coefficients.shape[1])
    seen = measured.view()
    seen.flags.writeable = False  # the controller reads the measurements; it cannot change them
    t0, dt = float(t_start), float(schedule.dt)
    step, status = 0, 0
    while step < n_steps:
        t = t0 + step * dt
        cubic_evaluate(nav_tuple[0], nav_tuple[1], nav_tuple[2], nav_tuple[3], t, nav)
        sensors.kernel(t, y, nav, sensor_p, sensor_state, measured)
        function(t, seen, nav, parameters, state, command)
        status, step = loop(y, t0, dt, step, min(step + control_every, n_steps), n_steps, control_every, drive_every,
                            output_every, truth_tuple, nav_tuple, plant_p, held_p, held_state, drive_p, drive_state,
                            command, u, rows, work, (0,), np.zeros(0), measured)
        if status != 0:
            break
    times = schedule.dt * output_every * np.arange(schedule.n_outputs)
    failure_time = np.nan if status == 0 else step * schedule.dt
    return RunResult(times, rows, int(status), failure_time, y)
