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

from shiftmass.kernels.closed_loop import compiled_loop, cubic_evaluate
from shiftmass.kernels.plugins import held_command
from shiftmass.models.control.sensors import PerfectSensors
from shiftmass.simulation.closed_loop import RunResult, Schedule, prepare_run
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
    if sensors is None:
        sensors = PerfectSensors()
    run = prepare_run(plant, driver, truth, navigation, y0, schedule, t_start, sensors)
    loop = compiled_loop(plant.derivative, plant.post_step, plant.record, controller.kernel, driver.kernel,
                         held_command.measurement)
    held_p, held_state = controller.parameters(), np.zeros(0)
    function, parameters, state = controller.function, controller.parameters_value, controller.state()
    nav = np.zeros(navigation.coefficients.shape[1])
    seen = run.measured.view()
    seen.flags.writeable = False  # the controller reads the measurements; it cannot change them
    t0, dt = float(t_start), float(schedule.dt)
    step, status = 0, 0
    while step < run.n_steps:
        t = t0 + step * dt
        cubic_evaluate(run.nav[0], run.nav[1], run.nav[2], run.nav[3], t, nav)
        sensors.kernel(t, run.y, nav, run.sensor_p, run.sensor_state, run.measured)
        function(t, seen, nav, parameters, state, run.command)
        status, step = loop(run.y, t0, dt, step, min(step + run.control_every, run.n_steps), run.n_steps,
                            run.control_every, run.drive_every, run.output_every, run.truth, run.nav, run.plant_p,
                            held_p, held_state, run.drive_p, run.drive_state, run.command, run.u, run.rows, run.work,
                            (0,), np.zeros(0), run.measured)
        if status != 0:
            break
    return run.result(schedule, status, step)
