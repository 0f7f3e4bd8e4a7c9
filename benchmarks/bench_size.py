"""Sizing benchmarks (issue 14), from a fresh process as a user runs the CLI (numba caches warm). Wall time
and CPU time of the whole process tree (load-independent) and the load average go to stderr.

- ``size.estimate``: ``shiftmass size examples/pid_yaw_sphere.toml --estimate --json`` at the scenario's
  altitude (the static balance of Eq. 37 and the linear closed loop of Eqs. 38–42 over the nominal flow of
  its 4 orbits), best of 5 after one unmeasured run. Target ≤ 1 s.
- ``size.paper_10cm``: size the mass fraction of the 10 cm sphere (examples/pid_yaw_realistic.toml: the
  paper's design point, d_p = 3 % R, yaw PID at 4 ω_n, ±0.9 R travel, "realistic" uncertainty profile) at
  5 altitudes (250–450 km) for |ψ| ≤ 5° in 99 % of runs with 95 % confidence, mass fraction 1–10 % on a
  10-value grid, one orbit per run, decisions at 299 samples (``--max-samples 299``), 2 worker processes;
  one run (a search is long). Target ≤ 120 s on the idle 2-core machine.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_engine_throughput import _load, _shiftmass, _wall  # noqa: E402  (the shared timing helpers)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "pid_yaw_sphere.toml"
REALISTIC = ROOT / "examples" / "pid_yaw_realistic.toml"
ALTITUDES = "250,300,350,400,450"


def estimate() -> tuple[float, str]:
    """Best of 5 fresh-process ``shiftmass size … --estimate`` (s), with bytecode caching on as for a user
    (an environment with PYTHONDONTWRITEBYTECODE set recompiles the package's ~50 modules on every start)."""
    command = [*_shiftmass(), "size", str(EXAMPLE), "--estimate", "--json"]
    saved = os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    try:
        _wall(command)
        best = min(_wall(command) for _ in range(5))
    finally:
        if saved is not None:
            os.environ["PYTHONDONTWRITEBYTECODE"] = saved
    print(_load(), file=sys.stderr)
    return best, "s"


def _tree_wall_and_cpu(command: list[str]) -> tuple[float, float]:
    """Wall time (s) of ``command`` and the CPU time (s) of its whole process tree: the pool workers are
    children of a fork server the command does not reap, so ``RUSAGE_CHILDREN`` misses them; their CPU
    times are polled (psutil, every 0.2 s; a worker lives for the whole search) and summed."""
    import subprocess
    import time

    import psutil

    start = time.perf_counter()
    process = subprocess.Popen(command, env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    root = psutil.Process(process.pid)
    seen: dict[int, float] = {}
    while process.poll() is None:
        try:
            members = [root, *root.children(recursive=True)]
        except psutil.NoSuchProcess:
            members = []
        for member in members:
            try:
                times = member.cpu_times()
                seen[member.pid] = max(seen.get(member.pid, 0.0), times.user + times.system)
            except psutil.NoSuchProcess:
                pass
        time.sleep(0.2)
    wall = time.perf_counter() - start
    if process.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{process.stderr.read()}")
    cpu = sum(seen.values())
    print(f"# size.paper_10cm: wall {wall:.1f} s, CPU of the process tree {cpu:.1f} s", file=sys.stderr)
    return wall, cpu


def paper_10cm() -> tuple[float, str]:
    """One fresh-process sizing search of the realistic 10 cm sphere at 5 altitudes (s)."""
    from shiftmass.simulation.scenario import load_scenario, with_overrides

    scenario = with_overrides(load_scenario(REALISTIC), {"scenario.name": "size_paper_10cm",
                                                         "orbit.duration_orbits": 1.0})
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "size_paper_10cm.toml"
        path.write_text(scenario.to_toml())
        print(_load(), file=sys.stderr)
        wall, _ = _tree_wall_and_cpu([*_shiftmass(), "size", str(path), "--require", "max_abs_euler[yaw] <= 5 deg",
                                      "--vary", "masses[0].mass_fraction=0.01..0.1", "--steps", "10", "--altitudes",
                                      ALTITUDES, "--max-samples", "299", "--workers", "2", "--json", "--out",
                                      str(Path(folder) / "out")])
    print(_load(), file=sys.stderr)
    return wall, "s"


BENCHMARKS = {"size.estimate": estimate, "size.paper_10cm": paper_10cm}
