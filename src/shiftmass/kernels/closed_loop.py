"""The closed-loop engine core: fixed-step RK4 plant, discrete controller and mass driver with zero-order
hold, interpolated environment, decimated outputs, divergence detection.

Plugins are numba kernels filling the *slots* of :data:`SLOTS`; their parameters are opaque tuples the
engine never looks into:

``plant_derivative(t, y, u, env, p, dy)``
    ẏ of the plant state ``y`` for the held actuator input ``u`` and the *truth* environment channels
    ``env`` at time t (s).
``plant_post_step(y, p) -> int``
    called after every step: renormalise what needs it (quaternions) and return 0, or 2 when the state
    has left the plant's valid envelope.
``plant_record(t, y, u, env, nav, p, row)``
    write one output row.
``sensor_step(t, y, nav, p, state, measured)``
    the sensors, run just before each controller update: write the measured state (same layout as ``y``:
    attitude determination, gyro, mass encoders) into ``measured``; may replace the measured channels of
    ``nav`` (the magnetometer reading), which the loop evaluates afresh before every later use.
``controller_step(t, measured, nav, p, state, command)``
    the flight-software controller: sees the measured state and the *navigation* channels ``nav``
    (on-board orbit knowledge), never the truth; writes ``command`` (mass position references and other
    actuator commands).
``driver_step(h, y, command, p, state, u)``
    the mass driver, run every ``h`` seconds: turns the command into the held plant input ``u``.

Compilation and caching: numba cannot cache a function that takes compiled functions as arguments, so the
loop is not compiled from here. :func:`compiled_loop` writes, once per plugin combination, a small module
into the (source-hash keyed) numba cache folder that imports the plugins under the slot names as module
globals and holds the source of :func:`loop_chunk`, compiled there with ``cache=True``: a second process
loads the machine code from disk and compiles nothing. Adding a slot is one entry in :data:`SLOTS`, one
call in :func:`loop_chunk` and one argument in the caller.

Reference counting: the loop is compiled without numba's reference counting (``_nrt=False``). With it, every
array taken from a parameter tuple and handed to a plugin costs an atomic incref/decref pair; on the mesh
host that was ≈ 45 % of the loop (4-orbit run with a no-op controller 0.080 → 0.043 s). Nothing on the loop's
path may allocate: the plugins keep their scratch in their parameters (e.g. ``steering.workspace``); a plugin that
allocates cannot be typed in such a loop, and :class:`Loop` says so (:class:`PluginAllocates`).

Chunks: :func:`loop_chunk` integrates steps ``first … last − 1`` of a run and keeps everything it needs
between calls in the caller's arrays (state, held command and input, controller and driver states and
the ``work`` buffers, whose truth-channel values carry over from one step to the next), so a run cut into
chunks gives the same bits as one call.

Tracks are ``(coefficients, t0, step, exp_mask)`` for ``cubic_evaluate``; times are seconds after the
track epoch, the run starting at ``t_start``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import os
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
from numba.core.errors import TypingError

from shiftmass.kernels.interpolation import cubic_evaluate

STATUS_OK = 0
STATUS_NON_FINITE = 1
STATUS_ENVELOPE = 2

SLOTS = ("plant_derivative", "plant_post_step", "plant_record", "controller_step", "driver_step", "sensor_step")
"""Plugin slots of the loop, in the order :func:`compiled_loop` takes them."""

GENERATED_PACKAGE = "shiftmass_loops"
"""Prefix of the module names of the generated loops."""

__all__ = ["STATUS_OK", "STATUS_NON_FINITE", "STATUS_ENVELOPE", "SLOTS", "compiled_loop", "loop_chunk",
           "work_buffers", "cubic_evaluate", "math", "np"]


def work_buffers(state_size: int, truth_channels: int, nav_channels: int) -> tuple:
    """Scratch and carry-over arrays of :func:`loop_chunk`: (k, tmp, total, env0, env_mid, env1, nav)."""
    return (np.zeros(state_size), np.zeros(state_size), np.zeros(state_size), np.zeros(truth_channels),
            np.zeros(truth_channels), np.zeros(truth_channels), np.zeros(nav_channels))


def loop_chunk(y, t_start, dt, first, last, n_steps, control_every, drive_every, output_every,
               truth, nav_track, plant_p, control_p, control_state, drive_p, drive_state, command, u, out, work,
               sensor_p, sensor_state, measured):
    """Integrate RK4 steps ``first … last − 1`` (of ``n_steps``) of ``dt`` seconds; ``y`` advanced in place.

    Source template of the generated loops (the plugin slots are globals of the generated module; see the
    module docstring). The controller runs every ``control_every`` steps, the driver every ``drive_every``
    steps, and an output row is written every ``output_every`` steps (rows 0 … n_steps // output_every of
    ``out``, the last one by the chunk that ends the run). Returns ``(status, step)``: status 0 when the
    chunk completed (``step`` = ``last``), 1 when the state became non-finite, 2 when it left the envelope,
    with the step at which that happened (rows after it are left NaN).
    """
    k, tmp, total, env0, env_mid, env1, nav = work
    size = y.shape[0]
    n_env = env0.shape[0]
    if first == 0:
        cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t_start, env0)
    for step in range(first, last):
        t = t_start + step * dt
        record = step % output_every == 0
        control = step % control_every == 0
        if record or control:
            cubic_evaluate(nav_track[0], nav_track[1], nav_track[2], nav_track[3], t, nav)
        if record:
            plant_record(t, y, u, env0, nav, plant_p, out[step // output_every])  # noqa: F821 (slot)
        if control:
            sensor_step(t, y, nav, sensor_p, sensor_state, measured)  # noqa: F821 (slot)
            controller_step(t, measured, nav, control_p, control_state, command)  # noqa: F821 (slot)
        if step % drive_every == 0:
            driver_step(drive_every * dt, y, command, drive_p, drive_state, u)  # noqa: F821 (slot)
        cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t + 0.5 * dt, env_mid)
        cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t + dt, env1)
        # rk4: begin (four call sites; a plant compiled into the loop gets RK4_ONE_CALL_SITE instead)
        plant_derivative(t, y, u, env0, plant_p, k)  # noqa: F821 (slot)
        for i in range(size):
            total[i] = k[i]
            tmp[i] = y[i] + 0.5 * dt * k[i]
        plant_derivative(t + 0.5 * dt, tmp, u, env_mid, plant_p, k)  # noqa: F821 (slot)
        for i in range(size):
            total[i] += 2.0 * k[i]
            tmp[i] = y[i] + 0.5 * dt * k[i]
        plant_derivative(t + 0.5 * dt, tmp, u, env_mid, plant_p, k)  # noqa: F821 (slot)
        for i in range(size):
            total[i] += 2.0 * k[i]
            tmp[i] = y[i] + dt * k[i]
        plant_derivative(t + dt, tmp, u, env1, plant_p, k)  # noqa: F821 (slot)
        # rk4: end
        finite = True
        for i in range(size):
            y[i] += (dt / 6.0) * (total[i] + k[i])
            if not math.isfinite(y[i]):
                finite = False
        if not finite:
            return STATUS_NON_FINITE, step + 1
        status = plant_post_step(y, plant_p)  # noqa: F821 (slot)
        if status != STATUS_OK:
            return status, step + 1
        for i in range(n_env):
            env0[i] = env1[i]
    if last == n_steps and n_steps % output_every == 0:
        t = t_start + n_steps * dt
        cubic_evaluate(nav_track[0], nav_track[1], nav_track[2], nav_track[3], t, nav)
        plant_record(t, y, u, env0, nav, plant_p, out[n_steps // output_every])  # noqa: F821 (slot)
    return STATUS_OK, last


RK4_ONE_CALL_SITE = """        # RK4 with one call site of the derivative: inlined once, not four times
        for stage in range(4):
            at, state, env = t, y, env0
            if stage == 1 or stage == 2:
                at, state, env = t + 0.5 * dt, tmp, env_mid
            elif stage == 3:
                at, state, env = t + dt, tmp, env1
            plant_derivative(at, state, u, env, plant_p, k)  # noqa: F821 (slot)
            if stage == 0:
                for i in range(size):
                    total[i] = k[i]
                    tmp[i] = y[i] + 0.5 * dt * k[i]
            elif stage == 1:
                for i in range(size):
                    total[i] += 2.0 * k[i]
                    tmp[i] = y[i] + 0.5 * dt * k[i]
            elif stage == 2:
                for i in range(size):
                    total[i] += 2.0 * k[i]
                    tmp[i] = y[i] + dt * k[i]
"""
"""The RK4 stages of :func:`loop_chunk` with one call site of the derivative (the same arithmetic, so the same
bits: tests/test_loop_cache.py), put in the generated loop in place of the four calls when the plant's
derivative is compiled into it: inlined once instead of four times (the 4-orbit sphere loop's first
compilation 20 → 13 s; 9 s with the derivative called). A called derivative keeps :func:`loop_chunk`'s four call
sites as they are."""


_loaded: dict[tuple, object] = {}  # per process: plugin combination → compiled loop dispatcher


def _kernel_reference(kernel) -> tuple[str, str]:
    """(module, name) under which a plugin kernel (a numba dispatcher at module level) is importable."""
    function = getattr(kernel, "py_func", None)
    if function is None:
        raise TypeError(f"plugin {kernel!r} is not a numba njit kernel")
    module, name = function.__module__, function.__qualname__
    if getattr(sys.modules.get(module), name, None) is not kernel:
        raise TypeError(f"plugin {module}.{name} must be a module-level njit kernel (found under that name)")
    return module, name


INLINE_ATTRIBUTE = "INLINE_IN_LOOP"
"""Name of a plugin module's tuple of the kernels it wants compiled into the loop (numba IR inlining) rather
than called. A called plugin takes its parameter tuple as some hundred flattened arguments per call;
inlined, the loop also keeps the parameters' loads out of the step. It pays for the small kernels run every
step: the sphere, yaw and sphere-with-wheels plants' derivatives (measured, interleaved, same machine, trajectories bit-identical:
4-orbit sphere detumbling at dt = 0.1 s 0.116 → 0.056 s, ``engine.closed_loop_4orbit`` 0.014–0.016 →
0.010 s). The price is compile time, paid once per plugin combination (the loop is cached on disk): the
box plant's derivative, whose Sentman panel sum inlined four times took the CubeSat loop's first
compilation from 13 to 44 s for no measurable gain, stays a call; so do the post-step and the mass driver, whose
inlining made the mesh host's loop ≈ 1.7× and the sphere's ≈ 1.2× slower."""


def _inlined(reference: tuple[str, str]) -> bool:
    module, name = reference
    return name in getattr(sys.modules[module], INLINE_ATTRIBUTE, ())


_INLINE_OPTIONS = ("error_model", "fastmath", "boundscheck")


def _inline_options(kernel) -> str:
    """The plugin's own numba options, as keyword arguments for its inlined copy."""
    options = getattr(kernel, "targetoptions", {})
    return "".join(f", {key}={options[key]!r}" for key in _INLINE_OPTIONS if options.get(key) is not None)


def _source_digest() -> str:
    import shiftmass

    return shiftmass.source_digest()


def loops_folder() -> Path:
    """Folder of the generated loop modules: in numba's cache folder, under the package source hash (so a
    changed plugin, kernel or loop never meets a module or machine code generated from older sources)."""
    import numba

    base = numba.config.CACHE_DIR or os.environ.get("NUMBA_CACHE_DIR") or tempfile.gettempdir()
    return Path(base) / "shiftmass-loops" / _source_digest()


def _module_source(references: list[tuple[str, str]], inline_options: list[str | None]) -> str:
    lines = ['"""Closed loop generated by shiftmass.kernels.closed_loop.compiled_loop for one plugin combination:',
             "the source of loop_chunk with the plugins bound as module globals, so numba can cache it. Do not",
             'edit: regenerated from the package sources."""', "",
             "from numba import njit", "",
             "from shiftmass.kernels.closed_loop import STATUS_NON_FINITE, STATUS_OK, cubic_evaluate, math, np"]
    for slot, (module, name), options in zip(SLOTS, references, inline_options):
        if options is None:
            lines.append(f"from {module} import {name} as {slot}")
        else:  # the plugin's own function, compiled into the loop (numba IR inlining) with its options
            lines += [f"from {module} import {name} as _{slot}",
                      f"{slot} = njit(inline=\"always\"{options})(_{slot}.py_func)"]
    source = inspect.getsource(loop_chunk)
    if inline_options[0] is not None:  # the derivative compiled into the loop: one call site
        begin, end = source.index("        # rk4: begin"), source.index("        # rk4: end\n")
        source = source[:begin] + RK4_ONE_CALL_SITE + source[end + len("        # rk4: end\n"):]
    lines += ["", "", source, "",
              'run_chunk = njit(cache=True, error_model="numpy", nogil=True, _nrt=False)(loop_chunk)', ""]
    return "\n".join(lines)


class PluginAllocates(TypeError):
    """A plugin of the loop could not be compiled without reference counting (it allocates an array)."""


RUNNING = threading.Lock()
"""Held while a compiled loop runs (see :class:`Loop`)."""


class Loop:
    """A generated loop (``run_chunk`` of its module), called like :func:`loop_chunk`. When numba cannot type it
    (most often a plugin that allocates, which a loop without reference counting cannot do; numba's own
    message follows), the error says so and what to do.

    The compiled loop releases the GIL (``nogil``), so that other threads of the process (the batch writer's
    prefetch, a progress display) go on while it runs; loops still run one at a time per process
    (:data:`RUNNING`): the work buffers and the plugins' scratch in their parameters are per process."""

    def __init__(self, module, references):
        self._chunk = module.run_chunk
        self._plugins = ", ".join(f"{module}.{name}" for module, name in references)

    def __call__(self, *arguments):
        try:
            with RUNNING:
                return self._chunk(*arguments)
        except TypingError as error:
            raise PluginAllocates(
                f"the closed loop with the plugins {self._plugins} could not be compiled. The loop runs without "
                "numba's reference counting, so no plugin may allocate (np.zeros, np.empty, array copies or "
                "slices returned from a function): keep scratch arrays in the plugin's parameters (docs/engine.md, "
                f"'Compilation'). numba said: {error}") from error


def compiled_loop(*kernels):
    """The loop (signature of :func:`loop_chunk`, plugins bound) for the plugin kernels given in the order of
    :data:`SLOTS`: generated once into :func:`loops_folder`, compiled on first call, cached on disk."""
    if len(kernels) != len(SLOTS):
        raise TypeError(f"compiled_loop takes {len(SLOTS)} kernels ({', '.join(SLOTS)}), got {len(kernels)}")
    key = tuple(id(kernel) for kernel in kernels)
    loop = _loaded.get(key)
    if loop is not None:
        return loop
    references = [_kernel_reference(kernel) for kernel in kernels]
    source = _module_source(references, [_inline_options(kernel) if _inlined(reference) else None
                                         for reference, kernel in zip(references, kernels)])
    label = "-".join(module.rsplit(".", 1)[-1] for module, _ in (references[0], references[3], references[4]))
    tag = hashlib.sha256(source.encode()).hexdigest()[:12]
    stem = f"loop_{label.replace('-', '_')}_{tag}"
    path = loops_folder() / f"{stem}.py"
    try:
        _write_once(path, source)
    except OSError:  # cache folder not writable: a private temporary folder (numba then compiles per process)
        path = Path(tempfile.gettempdir()) / f"shiftmass-loops-{os.getuid()}" / _source_digest() / f"{stem}.py"
        _write_once(path, source)
    name = f"{GENERATED_PACKAGE}.{stem}"
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    loop = _loaded[key] = Loop(module, references)
    return loop


def _write_once(path: Path, source: str) -> None:
    """Create ``path`` with ``source`` unless it already holds it; never rewrite an equal file (numba's cache
    index records the file's modification time) and never expose a partial file (concurrent workers)."""
    try:
        if path.read_text() == source:
            return
    except (OSError, UnicodeDecodeError):
        pass
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=path.stem, suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "w") as stream:
            stream.write(source)
        try:
            os.link(temporary, path)  # atomic, fails when another process created it first
        except FileExistsError:
            if path.read_text() != source:
                os.replace(temporary, path)
                temporary = None
        except OSError:  # a file system without hard links
            os.replace(temporary, path)
            temporary = None
    finally:
        if temporary is not None:
            os.unlink(temporary)
