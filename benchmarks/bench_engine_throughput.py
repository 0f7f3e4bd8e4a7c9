"""Throughput and cold-start benchmarks (issue 10; Basilisk 2.12.1 on the same machine class is the anchor):

- ``engine.import_engine``: wall time of a fresh ``python -c "import shiftmass.simulation.engine"``, best of
  5. Target ≤ 0.5 s.
- ``engine.cold_single_run``: wall time of the whole command ``shiftmass run examples/qf_detumble_sphere.toml
  --samples 1`` (the 4-orbit sphere example: HWM14, NRLMSISE-00, dt = 0.1 s) in a fresh process, numba cache
  warm (one unmeasured run first), best of 5 (the machine is shared: other load only lengthens a run). Target ≤ 0.9 s (Basilisk: 1.79 s).
- ``engine.track_4orbit_sphere``: the environment track one sample of that example needs (NRLMSISE-00, HWM14,
  co-rotation; no IGRF: neither the sphere plant nor quaternion feedback declares it), in a warm process,
  best of 5, each computed afresh (the engine's per-process track cache emptied first). Target ≤ 10 ms.
- ``engine.campaign_100``: wall time of the whole command ``shiftmass run … --samples 100 --workers 2`` of the
  quick sphere example at 4 orbits (dt = 1 s, 2 masses, co-rotation, C_D dispersed, nominal environment: all
  samples share one track) in batches of 25, fresh process, numba cache warm, best of 2. Target ≤ 2.5 s
  (Basilisk C++, 100 sequential runs: 77 s).
- ``engine.campaign_100_realistic``: the whole command ``shiftmass run examples/pid_yaw_realistic.toml --workers 2``
  — the uncertainty issue's "realistic 1-DOF scenario": 100 samples × 4 orbits of the paper's Figs. 5–6 design
  point (10 cm sphere, one mass, yaw PID) with ``profile = "realistic"`` (examples/profiles/realistic.toml: a
  distinct epoch, orbit phase, activity and truth atmosphere per sample, hence a distinct environment track,
  plus disturbances and sensor errors), as shipped (batches of 50), best of 2. Target ≤ 6 s.
- ``engine.realistic_track_to_loop``: the uncertainty issue's "each sample's environment must not cost more
  than its closed loop", measured: for 40 samples of that realistic 1-DOF scenario in a warm single-threaded
  child, the environment track (computed afresh: the track cache emptied) and the closed loop (the compiled
  run of the built sample) timed in turn for each sample; the value is median track / median loop (≤ 1 meets
  it), both medians on stderr.
- ``engine.campaign_100_realistic_sphere``: the harder 3-axis variant the earlier sessions measured under the
  name above: 100 samples × 4 orbits of the quick sphere example (two masses, quaternion feedback) with the
  realistic profile, batches of 10, best of 2. No target of its own.

Child processes run with the BLAS/OpenMP thread counts set to 1. On a shared machine other load only ever
lengthens a run, hence best-of; the load average is printed alongside (``# load ...`` on stderr).
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPHERE_4ORBIT = ROOT / "examples" / "qf_detumble_sphere.toml"
QUICK = ROOT / "examples" / "quick_sphere.toml"
REALISTIC_1DOF = ROOT / "examples" / "pid_yaw_realistic.toml"
SINGLE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def _load() -> str:
    return "# load average (1, 5, 15 min): " + ", ".join(f"{value:.2f}" for value in os.getloadavg())


def _shiftmass() -> list[str]:
    script = Path(sys.executable).parent / "shiftmass"
    return [str(script)] if script.exists() else [sys.executable, "-m", "shiftmass.cli.main"]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _wall(command: list[str]) -> float:
    """Wall time (s) of ``command``; its CPU time (the whole process tree, load-independent) on stderr."""
    cpu = _children_cpu()
    start = time.perf_counter()
    result = subprocess.run(command, env={**os.environ, **SINGLE_THREAD}, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{result.stderr}")
    print(f"# {Path(command[-1]).name if '--out' in command else command[-1]}: wall {wall:.3f} s, "
          f"CPU {_children_cpu() - cpu:.3f} s", file=sys.stderr)
    return wall


def import_engine() -> tuple[float, str]:
    """Best of 5 fresh-process imports of the engine (s)."""
    command = [sys.executable, "-c", "import shiftmass.simulation.engine"]
    _wall(command)
    best = min(_wall(command) for _ in range(5))
    print(_load(), file=sys.stderr)
    return best, "s"


def cold_single_run() -> tuple[float, str]:
    """Best of 5 fresh-process ``shiftmass run`` of the 4-orbit sphere example, 1 sample (s)."""
    with tempfile.TemporaryDirectory() as folder:
        def once(index: int) -> float:
            return _wall([*_shiftmass(), "run", str(SPHERE_4ORBIT), "--samples", "1", "--quiet",
                          "--out", str(Path(folder) / f"run-{index}")])

        once(0)  # fills the numba cache if anything is missing
        best = min(once(index) for index in range(1, 6))
    print(_load(), file=sys.stderr)
    return best, "s"


def track_4orbit_sphere() -> tuple[float, str]:
    """Best of 5 evaluations of one sample's environment track (s), in a warm single-threaded child."""
    result = subprocess.run([sys.executable, __file__, "track"], env={**os.environ, **SINGLE_THREAD},
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"track benchmark failed:\n{result.stderr}")
    print(_load(), file=sys.stderr)
    return float(result.stdout.strip().splitlines()[-1]), "s"


def _track_in_process() -> float:
    from shiftmass.simulation.dispersions import draw_sample
    from shiftmass.simulation.engine import _TRACKS, _track
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(SPHERE_4ORBIT)
    draw = draw_sample(scenario, 0)
    _track(scenario, draw)
    best = float("inf")
    for _ in range(5):
        _TRACKS.clear()  # the engine keeps the tracks it computed: measure an evaluation, not a look-up
        start = time.perf_counter()
        _track(scenario, draw)
        best = min(best, time.perf_counter() - start)
    return best


def realistic_track_to_loop() -> tuple[float, str]:
    """Median environment-track time over median closed-loop time per sample of the realistic 1-DOF scenario."""
    result = subprocess.run([sys.executable, __file__, "track-to-loop"], env={**os.environ, **SINGLE_THREAD},
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"track-to-loop benchmark failed:\n{result.stderr}")
    track_ms, loop_ms = (float(value) for value in result.stdout.strip().splitlines()[-1].split())
    print(f"# realistic 1-DOF sample, medians of 40: environment track {track_ms:.2f} ms, closed loop {loop_ms:.2f} ms",
          file=sys.stderr)
    print(_load(), file=sys.stderr)
    return track_ms / loop_ms, "x"


def _track_and_loop_in_process(samples: int = 40) -> tuple[float, float]:
    import statistics

    from shiftmass.simulation.dispersions import draw_sample
    from shiftmass.simulation.engine import _TRACKS, _track, build_sample, prepare
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(REALISTIC_1DOF)
    context = prepare(scenario)
    build_sample(scenario, 1, context).simulate()  # loads the compiled loop
    tracks, loops = [], []
    for index in range(2, 2 + samples):
        draw = draw_sample(scenario, index)
        _TRACKS.clear()
        start = time.perf_counter()
        _track(scenario, draw)
        tracks.append(time.perf_counter() - start)
        run = build_sample(scenario, index, context)
        start = time.perf_counter()
        run.simulate()
        loops.append(time.perf_counter() - start)
    return 1e3 * statistics.median(tracks), 1e3 * statistics.median(loops)


def campaign_100() -> tuple[float, str]:
    """Best of 2 fresh-process 100-sample, 4-orbit campaigns on 2 worker processes (s)."""
    return _campaign({"scenario.name": "campaign_100", "orbit.duration_orbits": 4.0, "campaign.samples": 100,
                      "campaign.batch_size": 25, "dispersions.orbit_phase_deg": 0.0})


def campaign_100_realistic() -> tuple[float, str]:
    """Best of 2 fresh-process runs of the shipped realistic 1-DOF campaign (100 samples × 4 orbits) on 2 worker
    processes (s)."""
    return _campaign({}, REALISTIC_1DOF)


def campaign_100_realistic_sphere() -> tuple[float, str]:
    """Best of 2 fresh-process 100-sample, 4-orbit realistic-profile campaigns of the quick (3-axis) sphere on 2
    worker processes (s)."""
    return _campaign({"scenario.name": "campaign_100_realistic", "scenario.profile": "realistic",
                      "orbit.duration_orbits": 4.0, "campaign.samples": 100, "campaign.batch_size": 10})


def _campaign(overrides: dict, base: Path = QUICK) -> tuple[float, str]:
    from shiftmass.simulation.scenario import load_scenario, with_overrides

    scenario = with_overrides(load_scenario(base), overrides)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{scenario.name}.toml"
        path.write_text(scenario.to_toml())

        def once(index: int) -> float:
            return _wall([*_shiftmass(), "run", str(path), "--workers", "2", "--quiet",
                          "--out", str(Path(folder) / f"campaign-{index}")])

        once(0)
        best = min(once(index) for index in range(1, 3))
    print(_load(), file=sys.stderr)
    return best, "s"


BENCHMARKS = {
    "engine.import_engine": import_engine,
    "engine.cold_single_run": cold_single_run,
    "engine.track_4orbit_sphere": track_4orbit_sphere,
    "engine.campaign_100": campaign_100,
    "engine.campaign_100_realistic": campaign_100_realistic,
    "engine.campaign_100_realistic_sphere": campaign_100_realistic_sphere,
    "engine.realistic_track_to_loop": realistic_track_to_loop,
}


if __name__ == "__main__":
    if sys.argv[1:] == ["track-to-loop"]:
        print(*_track_and_loop_in_process())
    else:
        print(_track_in_process())
