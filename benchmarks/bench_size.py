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


def paper_10cm() -> tuple[float, str]:
    """One fresh-process sizing search of the realistic 10 cm sphere at 5 altitudes (s)."""
    from shiftmass.simulation.scenario import load_scenario, with_overrides

    scenario = with_overrides(load_scenario(REALISTIC), {"scenario.name": "size_paper_10cm",
                                                         "orbit.duration_orbits": 1.0})
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "size_paper_10cm.toml"
        path.write_text(scenario.to_toml())
        print(_load(), file=sys.stderr)
        wall = _wall([*_shiftmass(), "size", str(path), "--require", "max_abs_euler[yaw] <= 5 deg",
                      "--vary", "masses[0].mass_fraction=0.01..0.1", "--steps", "10", "--altitudes", ALTITUDES,
                      "--max-samples", "299", "--workers", "2", "--json", "--out", str(Path(folder) / "out")])
    print(_load(), file=sys.stderr)
    return wall, "s"


BENCHMARKS = {"size.estimate": estimate, "size.paper_10cm": paper_10cm}
