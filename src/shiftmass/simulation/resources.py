"""Resource estimate of a scenario's campaign, made before any work starts (``shiftmass check`` and ``run``).

From the scenario alone (no model is built, so it answers at once for any sample count): the RK4 steps of
one sample, the output points, the size of the stored results, the memory one worker holds (a batch of
samples, the environment track of a sample) and an order-of-magnitude wall time. :func:`refusals` lists
what cannot fit — more than :data:`MAX_STEPS_PER_SAMPLE` steps in a sample, a worker needing more memory
than is available, results larger than the free disk at the output, a wall time beyond
:data:`MAX_WALL_TIME_S` — each with the estimate and the key to change; :func:`is_large` flags a campaign
worth announcing before it runs.

The per-step and per-point costs below are round numbers measured on this project's benchmarks (a 2-core
machine, ``BENCH engine.*``); the wall time they give is an order of magnitude, not a promise.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

MAX_STEPS_PER_SAMPLE = 10**9
"""More RK4 steps than this in one sample is refused (days of compute for a single sample)."""
MAX_WALL_TIME_S = 3.0e7
"""A campaign estimated to need more than about a year of wall time is refused."""
LARGE_WALL_TIME_S = 600.0
LARGE_OUTPUT_BYTES = 1 << 30
LARGE_MEMORY_FRACTION = 0.25

BYTES_PER_VALUE = 8
FIXED_COLUMNS = 12
"""Recorded columns per output point besides the masses: euler, omega, actuator and aerodynamic torques (3 each)."""
COLUMNS_PER_MASS = 2
"""Travel and travel rate."""
WHEEL_COLUMNS = 9
"""With ``[wheels]``: wheel momentum, wheel torque and magnetorquer dipole (3 each)."""
SAMPLE_OVERHEAD_BYTES = 4096
"""Per-sample metrics, draws, status (stored) — generous."""
BATCH_FILE_OVERHEAD_BYTES = 32 << 10
"""netCDF-4/HDF5 structure of one batch file (coordinates, attributes, B-trees)."""
BATCH_MEMORY_FACTOR = 3.0
"""Copies of a batch alive at once while it is stacked, its metrics computed and written."""
TRACK_POINT_BYTES = 2048
"""Environment samples, truth and navigation spline coefficients and temporaries per track point."""
WORKER_BASE_BYTES = 300 << 20
"""A worker process with numpy, numba, xarray and the compiled loop loaded."""
SECONDS_PER_STEP = {"sphere": 2e-6, "box": 6e-6, "mesh": 1e-5}
"""RK4 step of the closed loop (four plant derivatives, controller and driver updates), order of magnitude."""
SECONDS_PER_TRACK_POINT = 5e-5
"""Building the environment track (atmosphere, winds, field, Sun) per grid point."""
SECONDS_PER_SAMPLE = 0.02
"""Setting up one sample (draws, models, result dataset)."""
STARTUP_S = 10.0
"""Starting the workers and compiling (or loading from cache) the closed loop."""


@dataclass(frozen=True)
class ResourceEstimate:
    """Size of a campaign: per sample and in total (bytes, seconds)."""

    samples: int
    batch_size: int
    steps_per_sample: int
    outputs_per_sample: int
    track_points: int
    sample_bytes: int
    output_bytes: int
    worker_memory_bytes: int
    workers: int
    wall_time_s: float

    def lines(self) -> list[str]:
        """The estimate as text, one line per quantity."""
        return [
            f"steps      {self.steps_per_sample:,} RK4 steps per sample, {self.outputs_per_sample:,} output points, "
            f"{self.samples:,} samples",
            f"output     {size_text(self.output_bytes)} of results ({size_text(self.sample_bytes)} per sample)",
            f"memory     {size_text(self.worker_memory_bytes)} per worker (a batch of {self.batch_size:,} samples and "
            f"a {self.track_points:,}-point environment track)",
            f"wall time  ~{duration_text(self.wall_time_s)} on {self.workers} worker(s) (order of magnitude)",
        ]


def estimate(scenario, workers: int | None = None) -> ResourceEstimate:
    """The resource estimate of ``scenario``'s campaign on ``workers`` workers (default: all cores)."""
    from shiftmass.simulation.executors import available_cores

    dt = scenario.integrator.dt
    duration = scenario.orbit.duration
    ratio = duration / dt
    steps = max(1, math.ceil(ratio - 1e-9 * max(1.0, ratio))) if math.isfinite(ratio) else math.inf
    every = max(1, round(scenario.outputs.interval / dt))
    outputs = steps // every + 1 if math.isfinite(steps) else math.inf
    columns = FIXED_COLUMNS + COLUMNS_PER_MASS * len(scenario.masses)
    if scenario.wheels is not None:
        columns += WHEEL_COLUMNS
    sample_bytes = outputs * columns * BYTES_PER_VALUE + SAMPLE_OVERHEAD_BYTES
    samples = scenario.campaign.samples
    batch = min(scenario.campaign.batch_size, samples)
    track_points = math.ceil(duration / scenario.environment.track_step) + 1
    worker_memory = WORKER_BASE_BYTES + BATCH_MEMORY_FACTOR * batch * sample_bytes + track_points * TRACK_POINT_BYTES
    workers = max(1, min(workers or available_cores(), math.ceil(samples / batch)))
    kind = next((name for name in ("mesh", "box") if type(scenario.host).__name__.lower().startswith(name)), "sphere")
    per_sample = steps * SECONDS_PER_STEP[kind] + track_points * SECONDS_PER_TRACK_POINT + SECONDS_PER_SAMPLE
    return ResourceEstimate(samples, batch, _whole(steps), _whole(outputs), track_points, _whole(sample_bytes),
                            _whole(samples * sample_bytes + math.ceil(samples / batch) * BATCH_FILE_OVERHEAD_BYTES),
                            _whole(worker_memory), workers,
                            STARTUP_S + per_sample * samples / workers)


def available_memory() -> int | None:
    """Memory available to new processes (bytes): MemAvailable of /proc/meminfo, else psutil, else None."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import psutil
    except ImportError:
        return None
    return int(psutil.virtual_memory().available)


def free_disk(path: Path) -> int | None:
    """Free bytes on the file system that holds ``path`` (or would hold it once created)."""
    folder = Path(os.path.abspath(path))
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return shutil.disk_usage(folder).free
    except OSError:
        return None


def refusals(found: ResourceEstimate, out: Path | None = None, already_written: int = 0,
             memory: int | None = None, disk: int | None = None) -> list[str]:
    """Why the campaign cannot run here (empty when it fits): each reason gives the estimate and the key to
    change. ``out`` is the output folder (its free disk is checked unless ``disk`` is given);
    ``already_written`` bytes of results are there already (a resumed campaign)."""
    reasons = []
    if found.steps_per_sample > MAX_STEPS_PER_SAMPLE:
        reasons.append(f"{found.steps_per_sample:.3g} RK4 steps per sample exceed the limit of "
                       f"{MAX_STEPS_PER_SAMPLE:.0e}: raise integrator.dt_s or shorten orbit.duration_orbits / "
                       "orbit.duration_s")
    memory = available_memory() if memory is None else memory
    if memory is not None and found.worker_memory_bytes > memory:
        reasons.append(f"a worker needs ~{size_text(found.worker_memory_bytes)} of memory but "
                       f"{size_text(memory)} is available: lower campaign.batch_size, raise outputs.interval_s or "
                       "shorten the orbit duration")
    elif memory is not None and found.worker_memory_bytes * found.workers > memory:
        reasons.append(f"{found.workers} workers need ~{size_text(found.worker_memory_bytes * found.workers)} of "
                       f"memory but {size_text(memory)} is available: use fewer --workers or lower "
                       "campaign.batch_size")
    if out is not None:
        disk = free_disk(out) if disk is None else disk
        needed = found.output_bytes - already_written
        if disk is not None and needed > disk:
            reasons.append(f"the results need ~{size_text(needed)} but {size_text(disk)} is free at {out}: lower "
                           "campaign.samples (or --samples), raise outputs.interval_s, or choose another --out")
    if found.wall_time_s > MAX_WALL_TIME_S:
        reasons.append(f"the campaign would take ~{duration_text(found.wall_time_s)} on {found.workers} worker(s): "
                       "lower campaign.samples (or --samples), raise integrator.dt_s or shorten the orbit duration")
    return reasons


def is_large(found: ResourceEstimate, memory: int | None = None) -> bool:
    """Whether the campaign is worth announcing before it starts (long, big output, much memory)."""
    memory = available_memory() if memory is None else memory
    return (found.wall_time_s > LARGE_WALL_TIME_S or found.output_bytes > LARGE_OUTPUT_BYTES
            or (memory is not None and found.worker_memory_bytes * found.workers > LARGE_MEMORY_FRACTION * memory))


def size_text(count: float) -> str:
    """Bytes in binary units (``12.3 MiB``)."""
    if not math.isfinite(count):
        return "∞ B"
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(count) < 1024 or unit == "PiB":
            return f"{count:.0f} {unit}" if unit == "B" else f"{count:.3g} {unit}"
        count /= 1024
    return f"{count:.3g} PiB"


def duration_text(seconds: float) -> str:
    """A duration rounded for a human (``40 s``, ``3 min``, ``5 h``, ``2 days``, ``3e+04 years``)."""
    if not math.isfinite(seconds):
        return "forever"
    for limit, unit, size in ((120, "s", 1), (7200, "min", 60), (172800, "h", 3600), (3.15e7 * 2, "days", 86400)):
        if seconds < limit:
            return f"{seconds / size:.2g} {unit}"
    return f"{seconds / 3.156e7:.2g} years"


def _whole(value) -> int:
    return int(value) if math.isfinite(value) else 2**63 - 1


def for_points(found: ResourceEstimate, points: int) -> ResourceEstimate:
    """The estimate of ``points`` design points of the same size (a sweep)."""
    from dataclasses import replace

    return replace(found, samples=found.samples * points, output_bytes=found.output_bytes * points,
                   wall_time_s=found.wall_time_s * points)


class ResourceError(ValueError):
    """A campaign that cannot fit this machine; the message lists why, with the estimate."""

    def __init__(self, source: str, reasons: list[str], found: ResourceEstimate):
        self.reasons, self.estimate = tuple(reasons), found
        lines = "\n".join(f"  - {reason}" for reason in reasons)
        details = "\n".join(f"  {line}" for line in found.lines())
        super().__init__(f"{source}: the campaign does not fit this machine:\n{lines}\n estimate:\n{details}")


def check_fits(scenario, out: Path | None = None, workers: int | None = None, points: int = 1,
               already_written: int = 0) -> ResourceEstimate:
    """The estimate of ``scenario`` (``points`` design points); raises :class:`ResourceError` when it cannot
    fit (see :func:`refusals`)."""
    found = estimate(scenario, workers)
    if points > 1:
        found = for_points(found, points)
    reasons = refusals(found, out, already_written)
    if reasons:
        raise ResourceError(scenario.source, reasons, found)
    return found
