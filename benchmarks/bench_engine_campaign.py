"""Campaign benchmarks: parallel speedup of local processes, per-sample overhead of the campaign machinery,
and peak memory of a 10,000-sample campaign.

Each measurement runs in a child process with the BLAS/OpenMP thread counts set to 1 (one core per process;
threaded BLAS only adds scatter on a shared machine), on the shipped ``examples/quick_sphere.toml``:

- ``engine.parallel_speedup``: wall(1 worker process) / wall(2 worker processes) of a realistic 100-sample
  campaign: the 4-orbit sphere example (``examples/qf_detumble_sphere.toml``: HWM14, NRLMSISE-00, C_D,
  attitude and rate dispersed) at dt = 1 s with the orbit phase and a 30-day epoch offset dispersed, so every
  sample builds its own environment track, in batches of 10. Each pool is warmed up first (package import
  and numba cache load, a fixed cost of any campaign), so the ratio is the scaling of the batch work itself;
  best of 2 interleaved runs of each (other load on a shared machine only lengthens a run). Target ≥ 1.8.
- ``engine.per_sample_overhead``: (campaign wall − Σ pure ``simulate_sample`` time) / n on the serial
  executor, 1,000 samples in the scenario's batches of 50; the orbit phase is fixed so all samples share
  the prepared environment track and the pure compute (≈ 5 ms per sample) adds little timing noise to
  the difference. The overhead is batch assembly, metrics, netCDF writes and bookkeeping. Target ≤ 0.005 s.
- ``engine.peak_memory_10k``: peak resident memory (GB) of the whole process tree (campaign process and its
  2 workers, sampled every 20 ms with psutil) of a 10,000-sample, 4-orbit campaign with 60 s outputs in
  batches of 50; orbit phase fixed as above (it changes compute time, not what is held). Memory grows
  with the batch size and the output points, never with the steps or the number of samples: batches
  stream to disk and at most 2 per worker are in flight. Target ≤ 2 GB.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

SINGLE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quick_sphere.toml"
REALISTIC = Path(__file__).resolve().parents[1] / "examples" / "qf_detumble_sphere.toml"
REALISTIC_OVERRIDES = {"integrator.dt_s": 1.0, "driver.rate_hz": 1.0, "campaign.batch_size": 10,
                       "dispersions.orbit_phase_deg": {"distribution": "uniform", "low": 0.0, "high": 360.0},
                       "dispersions.epoch_offset_days": {"distribution": "uniform", "low": 0.0, "high": 30.0}}
SPEEDUP_SAMPLES = 100
SPEEDUP_REPETITIONS = 2
OVERHEAD_SAMPLES = 1_000
MEMORY_SAMPLES = 10_000
BATCH_SIZE = 50
MEMORY_POLL_S = 0.02


def _scenario(samples: int, example: Path = EXAMPLE, **overrides):
    from shiftmass.simulation.scenario import load_scenario, with_overrides

    settings = {"campaign.samples": samples, "campaign.batch_size": BATCH_SIZE, **overrides}
    return with_overrides(load_scenario(example), settings)


def _timed_campaign(scenario, executor, folder: Path) -> float:
    from shiftmass.simulation.campaign import run_campaign

    start = time.perf_counter()
    run_campaign(scenario, folder, executor, progress=False)
    return time.perf_counter() - start


def _speedup() -> float:
    from shiftmass.simulation.executors import ProcessExecutor

    scenario = _scenario(SPEEDUP_SAMPLES, REALISTIC, **REALISTIC_OVERRIDES)
    warm_up = _scenario(4, REALISTIC, **{**REALISTIC_OVERRIDES, "campaign.batch_size": 1})
    walls = {1: [], 2: []}
    with tempfile.TemporaryDirectory() as folder:
        pools = {workers: ProcessExecutor(workers) for workers in walls}
        try:
            for workers, pool in pools.items():
                _timed_campaign(warm_up, pool, Path(folder) / f"warm-{workers}")
            for repetition in range(SPEEDUP_REPETITIONS):  # interleaved, best of each: load spikes of a shared
                for workers, pool in pools.items():       # machine only ever lengthen a run
                    out = Path(folder) / f"campaign-{workers}-{repetition}"
                    cpu = _children_cpu_seconds()
                    walls[workers].append(_timed_campaign(scenario, pool, out))
                    cpu = _children_cpu_seconds() - cpu
                    print(f"# {workers} worker(s): wall {walls[workers][-1]:.2f} s, worker CPU {cpu:.2f} s "
                          f"({cpu / walls[workers][-1] / workers:.0%} of the cores)", file=sys.stderr)
                    shutil.rmtree(out)
        finally:
            for pool in pools.values():
                pool.close()
    return min(walls[1]) / min(walls[2])


def _children_cpu_seconds() -> float:
    """User + system CPU time (s) of the live descendants of this process (psutil)."""
    import psutil

    total = 0.0
    for process in psutil.Process().children(recursive=True):
        try:
            times = process.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


def _overhead() -> float:
    from shiftmass.simulation.engine import prepare, simulate_sample
    from shiftmass.simulation.executors import SerialExecutor

    scenario = _scenario(OVERHEAD_SAMPLES, **{"dispersions.orbit_phase_deg": 0.0})
    context = prepare(scenario)
    simulate_sample(scenario, 0, context)  # compile / load the numba cache

    def pure() -> float:
        start = time.perf_counter()
        for index in range(OVERHEAD_SAMPLES):
            simulate_sample(scenario, index, context)
        return time.perf_counter() - start

    with tempfile.TemporaryDirectory() as folder:
        before = pure()
        wall = _timed_campaign(scenario, SerialExecutor(), Path(folder) / "campaign")
        after = pure()
    simulate = 0.5 * (before + after)
    print(f"# campaign {wall:.2f} s, pure simulate {before:.2f} / {after:.2f} s", file=sys.stderr)
    return (wall - simulate) / OVERHEAD_SAMPLES


def _peak_memory() -> float:
    import psutil

    from shiftmass.simulation.executors import ProcessExecutor

    scenario = _scenario(MEMORY_SAMPLES, **{"dispersions.orbit_phase_deg": 0.0, "orbit.duration_orbits": 4.0,
                                            "outputs.interval_s": 60.0})
    me = psutil.Process()
    peak = [0]
    done = threading.Event()

    def tree_rss() -> int:
        total = 0
        for process in [me, *me.children(recursive=True)]:
            try:
                total += process.memory_info().rss
            except psutil.NoSuchProcess:
                continue
        return total

    def watch() -> None:
        while not done.is_set():
            peak[0] = max(peak[0], tree_rss())
            time.sleep(MEMORY_POLL_S)

    watcher = threading.Thread(target=watch, daemon=True)
    folder = tempfile.mkdtemp()
    watcher.start()
    try:
        with ProcessExecutor(2) as executor:
            wall = _timed_campaign(scenario, executor, Path(folder) / "campaign")
    finally:
        done.set()
        watcher.join()
        size = sum(path.stat().st_size for path in Path(folder).rglob("*.nc"))
        shutil.rmtree(folder)
    print(f"# {MEMORY_SAMPLES} samples in {wall:.1f} s, {size / 1e9:.2f} GB on disk", file=sys.stderr)
    return peak[0] / 1e9


MEASUREMENTS = {"speedup": _speedup, "overhead": _overhead, "memory": _peak_memory}


def _in_child(name: str) -> float:
    result = subprocess.run([sys.executable, __file__, name], env={**os.environ, **SINGLE_THREAD},
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"campaign benchmark {name} failed:\n{result.stderr}")
    sys.stderr.write("".join(line + "\n" for line in result.stderr.splitlines() if line.startswith("#")))
    return float(result.stdout.strip().splitlines()[-1])


def parallel_speedup() -> tuple[float, str]:
    """wall(1 process) / wall(2 processes), realistic 100-sample campaign."""
    return _in_child("speedup"), "x"


def per_sample_overhead() -> tuple[float, str]:
    """Seconds of campaign machinery per sample on the serial executor."""
    return _in_child("overhead"), "s"


def peak_memory_10k() -> tuple[float, str]:
    """Peak resident memory (GB) of the process tree of a 10,000-sample, 4-orbit campaign."""
    return _in_child("memory"), "GB"


BENCHMARKS = {
    "engine.parallel_speedup": parallel_speedup,
    "engine.per_sample_overhead": per_sample_overhead,
    "engine.peak_memory_10k": peak_memory_10k,
}


if __name__ == "__main__":
    print(MEASUREMENTS[sys.argv[1]]())
