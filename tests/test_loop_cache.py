"""Compiled-loop caching and chunking: a second process compiles nothing for each shipped plugin combination
and gives the same bits as a cold (freshly compiling) one; a run cut into chunks gives the same bits as one
call, failures included; the chunk hook runs between chunks and can stop a run."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shiftmass.simulation import closed_loop
from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.scenario import load_scenario, with_overrides

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"
COMBINATIONS = {  # one shipped example per plugin combination (plant, controller, driver, sensors)
    "sphere + quaternion feedback": "quick_sphere.toml",
    "yaw + PID": "pid_yaw_sphere.toml",
    "yaw + PID, realistic sensors and disturbances": "pid_yaw_realistic.toml",
    "box + magnetic LQR": "lqr_cubesat.toml",
    "mesh + magnetic LQR": "mesh_6u.toml",
    "sphere + adaptive law, realistic": "adaptive_sphere.toml",
    "sphere + reaction wheels + wheel controller": "wheels_sphere_masses_unloading.toml",
}
SHORT = {"orbit.duration_s": 300.0, "outputs.interval_s": 10.0}

# Run in a child process: sample 0 of each example, counting numba compilations ("numba:compile" events
# fire only when numba compiles, not when it loads machine code from its cache).
CHILD = r"""
import hashlib, json, sys
from numba.core import event
from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.scenario import load_scenario, with_overrides
report = {}
for path in sys.argv[2:]:
    with event.install_recorder("numba:compile") as recorder:
        run = build_sample(with_overrides(load_scenario(path), json.loads(sys.argv[1])), 0)
        result = run.simulate()
    compiled = sorted({ev.data["dispatcher"].py_func.__qualname__ for _, ev in recorder.buffer if ev.is_start})
    digest = hashlib.sha256(result.rows.tobytes() + result.final_state.tobytes()).hexdigest()
    report[path] = {"compiled": compiled, "digest": digest, "status": result.status}
print(json.dumps(report))
"""


def run_child(paths, environment=None) -> dict:
    env = {**os.environ, **(environment or {})}
    result = subprocess.run([sys.executable, "-c", CHILD, json.dumps(SHORT), *map(str, paths)], env=env,
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.splitlines()[-1])


def in_process_digest(path) -> str:
    import hashlib

    result = build_sample(with_overrides(load_scenario(path), SHORT), 0).simulate()
    return hashlib.sha256(result.rows.tobytes() + result.final_state.tobytes()).hexdigest()


def test_second_process_compiles_nothing_for_each_shipped_combination():
    paths = [EXAMPLES / name for name in COMBINATIONS.values()]
    first = run_child(paths)  # fills the package's numba cache if anything is missing
    second = run_child(paths)
    for name, path in zip(COMBINATIONS, paths):
        assert second[str(path)]["compiled"] == [], f"{name}: the second process compiled {second[str(path)]}"
        assert second[str(path)]["digest"] == first[str(path)]["digest"], name
        assert second[str(path)]["digest"] == in_process_digest(path), name


@pytest.mark.slow
def test_cold_compiled_loop_gives_the_bits_of_the_cached_one(tmp_path):
    """A fresh numba cache (everything compiled in that process) against the package cache (loaded)."""
    path = EXAMPLES / "quick_sphere.toml"
    cold = run_child([path], {"NUMBA_CACHE_DIR": str(tmp_path / "numba")})[str(path)]
    assert "loop_chunk" in cold["compiled"]  # it really compiled the loop
    warm = run_child([path], {"NUMBA_CACHE_DIR": str(tmp_path / "numba")})[str(path)]
    assert warm["compiled"] == []
    assert cold["digest"] == warm["digest"] == in_process_digest(path)


def chunked(run, chunk_steps):
    return closed_loop.simulate(run.plant, run.controller, run.driver, run.truth, run.navigation, run.initial_state,
                                run.schedule, chunk_steps=chunk_steps, sensors=run.sensors)


@pytest.mark.parametrize("example", COMBINATIONS.values())
def test_chunked_run_gives_the_bits_of_one_call(example):
    run = build_sample(with_overrides(load_scenario(EXAMPLES / example), SHORT), 1)
    whole = chunked(run, run.schedule.n_steps)
    # (an output without its source is NaN by design: the sphere's magnetorquer dipole with no field channel)
    assert whole.status == 0 and np.isfinite(whole.final_state).all()
    for steps in (1, 7, 64):  # chunk ends on and off the control, drive and output periods
        parts = chunked(run, steps)
        assert parts.status == whole.status
        assert np.array_equal(parts.rows, whole.rows, equal_nan=True)
        assert np.array_equal(parts.final_state, whole.final_state)
    adaptive = run.simulate()
    assert np.array_equal(adaptive.rows, whole.rows, equal_nan=True)
    assert np.array_equal(adaptive.final_state, whole.final_state)


def test_chunked_failure_stops_at_the_same_step():
    """A sample whose truth force turns non-finite mid-run (NaN spline coefficients from 100 s on): same
    status, failure time and NaN rows in chunks as in one call."""
    run = build_sample(with_overrides(load_scenario(EXAMPLES / "quick_sphere.toml"), SHORT), 0)
    coefficients = run.truth.coefficients.copy()
    first_bad = int(np.ceil((100.0 - run.truth.t0) / run.truth.step))
    coefficients[first_bad:] = np.nan
    run = dataclasses.replace(run, truth=dataclasses.replace(run.truth, coefficients=coefficients))
    whole = chunked(run, run.schedule.n_steps)
    assert whole.status == 1 and 90.0 < whole.failure_time <= 110.0
    for steps in (3, 50):
        parts = chunked(run, steps)
        assert parts.status == whole.status and parts.failure_time == whole.failure_time
        assert np.array_equal(parts.rows, whole.rows, equal_nan=True)
        assert np.array_equal(parts.final_state, whole.final_state, equal_nan=True)


def test_chunk_hook_runs_between_chunks_and_can_stop_a_run():
    run = build_sample(with_overrides(load_scenario(EXAMPLES / "quick_sphere.toml"), SHORT), 0)
    calls = []

    class Stop(Exception):
        pass

    def hook():
        calls.append(1)
        if len(calls) == 3:
            raise Stop

    previous = closed_loop.set_chunk_hook(hook)
    try:
        with pytest.raises(Stop):
            chunked(run, 10)
    finally:
        closed_loop.set_chunk_hook(previous)
    assert len(calls) == 3
    calls.clear()
    chunked(run, 10)  # hook removed
    assert calls == []


ALLOCATING_PLUGIN = '''
import numpy as np
from numba import njit


@njit(cache=False)
def step(t, y, nav, p, state, command):
    scratch = np.zeros(command.shape[0])
    for i in range(command.shape[0]):
        command[i] = scratch[i]
'''


def test_a_plugin_that_allocates_is_named_with_what_to_do(tmp_path, monkeypatch):
    """The loop runs without numba's reference counting; a controller plugin that allocates cannot be compiled
    into it, and the error names the plugins and the remedy (scratch in the parameters) instead of numba's
    typing trace alone."""
    from shiftmass.kernels.closed_loop import PluginAllocates

    (tmp_path / "allocating_controller.py").write_text(ALLOCATING_PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    import allocating_controller

    run = build_sample(with_overrides(load_scenario(EXAMPLES / "quick_sphere.toml"), SHORT), 0)

    @dataclasses.dataclass(frozen=True)
    class Allocating:
        inner: object
        kernel = staticmethod(allocating_controller.step)

        def parameters(self):
            return self.inner.parameters()

        def state(self):
            return self.inner.state()

    with pytest.raises(PluginAllocates) as caught:
        closed_loop.simulate(run.plant, Allocating(run.controller), run.driver, run.truth, run.navigation,
                             run.initial_state, run.schedule, sensors=run.sensors)
    message = str(caught.value)
    assert "allocating_controller.step" in message
    assert "reference counting" in message and "parameters" in message
    assert "zeros" in message  # numba's own account follows


def _same_bits_inlined_and_called(run, called_derivative):
    """Fly ``run`` (its plant's derivative compiled into the loop) and the same run with the plant's derivative
    replaced by ``called_derivative`` (a wrapper that is called); assert the same status 0, rows and final state,
    bit for bit, and return the first result."""
    @dataclasses.dataclass(frozen=True)
    class CalledPlant(type(run.plant)):
        derivative = staticmethod(called_derivative)

    called = dataclasses.replace(run, plant=CalledPlant(**{f.name: getattr(run.plant, f.name)
                                                           for f in dataclasses.fields(run.plant)}))
    inlined_result, called_result = run.simulate(), called.simulate()
    assert inlined_result.status == called_result.status == 0
    assert np.array_equal(inlined_result.rows, called_result.rows, equal_nan=True)
    assert np.array_equal(inlined_result.final_state, called_result.final_state)
    return inlined_result


CALLED_SPHERE_DERIVATIVE = '''
from numba import njit

from shiftmass.kernels.plugins import sphere_plant


@njit(cache=False, error_model="numpy")
def derivative(t, y, u, env, p, dy):
    sphere_plant.derivative(t, y, u, env, p, dy)
'''


def test_inlined_derivative_with_one_rk4_call_site_gives_the_bits_of_the_called_one(tmp_path, monkeypatch):
    """The sphere plant's derivative is compiled into the loop (INLINE_IN_LOOP) and the RK4 stages then share
    one call site (closed_loop.RK4_ONE_CALL_SITE); the same plant behind a wrapper module that does not ask for
    inlining runs the loop's four call sites. Both give the same trajectory, bit for bit."""
    from shiftmass.kernels import closed_loop as kernel_loop
    from shiftmass.kernels.plugins import sphere_plant

    assert "derivative" in sphere_plant.INLINE_IN_LOOP
    (tmp_path / "called_sphere_derivative.py").write_text(CALLED_SPHERE_DERIVATIVE)
    monkeypatch.syspath_prepend(str(tmp_path))
    import called_sphere_derivative

    run = build_sample(with_overrides(load_scenario(EXAMPLES / "qf_detumble_sphere.toml"), SHORT), 2)
    references = [("shiftmass.kernels.plugins.sphere_plant", "derivative"), ("called_sphere_derivative", "derivative")]
    assert [kernel_loop._inlined(reference) for reference in references] == [True, False]

    inlined_result = _same_bits_inlined_and_called(run, called_sphere_derivative.derivative)
    moved = np.abs(inlined_result.rows[-1, :3] - inlined_result.rows[0, :3]).max()
    assert moved > 1e-3  # the attitude moved: the comparison is not of a resting state


CALLED_WHEEL_DERIVATIVE = '''
from numba import njit

from shiftmass.kernels.plugins import reaction_wheels


@njit(cache=False, error_model="numpy")
def sphere_derivative(t, y, u, env, p, dy):
    reaction_wheels.sphere_derivative(t, y, u, env, p, dy)
'''


def test_inlined_wheel_plant_derivative_gives_the_bits_of_the_called_one(tmp_path, monkeypatch):
    """The sphere-with-wheels derivative is compiled into the loop too (reaction_wheels.INLINE_IN_LOOP): the
    savings study's sphere, its wheels under the wheel attitude loop with mass unloading, under the realistic
    profile (disturbances, sensor errors) flies the same trajectory, bit for bit, as the same plant called
    through a wrapper that does not ask for inlining."""
    from shiftmass.analyses import savings
    from shiftmass.kernels import closed_loop as kernel_loop
    from shiftmass.kernels.plugins import reaction_wheels
    from shiftmass.simulation.engine import prepare
    from shiftmass.simulation.scenario import parse_scenario

    assert "sphere_derivative" in reaction_wheels.INLINE_IN_LOOP
    (tmp_path / "called_wheel_derivative.py").write_text(CALLED_WHEEL_DERIVATIVE)
    monkeypatch.syspath_prepend(str(tmp_path))
    import called_wheel_derivative

    references = [("shiftmass.kernels.plugins.reaction_wheels", "sphere_derivative"),
                  ("called_wheel_derivative", "sphere_derivative")]
    assert [kernel_loop._inlined(reference) for reference in references] == [True, False]
    scenario = parse_scenario(savings.scenario_document("sphere_25cm", 300.0, 1, 0.2), source="test_loop_cache")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd
    run = savings.configurations(build_sample(scenario, 0, context), "sphere_25cm", drag_scale)["wheels_masses"]

    assert run.plant.derivative is reaction_wheels.sphere_derivative
    inlined_result = _same_bits_inlined_and_called(run, called_wheel_derivative.sphere_derivative)
    wheel_momentum = inlined_result.final_state[-3:]
    assert np.abs(wheel_momentum).max() > 1e-6  # the wheels worked: the comparison is not of idle wheels


def test_the_compiled_loop_releases_the_gil_and_runs_one_at_a_time(monkeypatch):
    """The loop is compiled ``nogil`` (kernels/closed_loop.py, ``Loop``): a Python thread keeps running while a
    chunk runs — with the GIL held it would get no time slice at all for the chunk's whole duration — and the
    chunks hold ``RUNNING``, so two loops never run at once in one process (their scratch is per process)."""
    import threading
    import time as clock

    from shiftmass.kernels import closed_loop as kernel_loop

    run = build_sample(load_scenario(EXAMPLES / "qf_detumble_sphere.toml"), 0)
    run.simulate()  # loaded (or compiled) before anything is timed
    lock = kernel_loop.RUNNING
    spans = []

    class Recorded:
        def __enter__(self):
            assert not lock.locked()  # nothing else runs a loop now
            lock.acquire()
            spans.append([clock.perf_counter(), None])

        def __exit__(self, *exc):
            spans[-1][1] = clock.perf_counter()
            lock.release()

    monkeypatch.setattr(kernel_loop, "RUNNING", Recorded())
    ticks, stop = [], threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(clock.perf_counter())

    counter = threading.Thread(target=count)
    counter.start()
    try:
        run.simulate()
    finally:
        stop.set()
        counter.join()
    ticks = np.array(ticks)
    longest = max(spans, key=lambda span: span[1] - span[0])
    duration = longest[1] - longest[0]
    assert duration > 0.01, spans  # a chunk long enough to tell (4 orbits at dt = 0.1 s)
    inside = ticks[(ticks > longest[0]) & (ticks < longest[1])]
    gaps = np.diff(np.concatenate([[longest[0]], inside, [longest[1]]]))
    assert gaps.max() < 0.5 * duration, (gaps.max(), duration, inside.size)
