"""The sample path imports only what a run needs: importing the engine (and building and running one
sample of a sphere scenario) pulls in no plotting, cluster, dataframe, control-design or analysis module."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quick_sphere.toml"
HEAVY = ("matplotlib", "dask", "distributed", "pandas", "control", "xarray", "shiftmass.analyses", "shiftmass.cli",
         "rich", "ppigrf", "scipy.signal", "scipy.stats", "scipy.integrate")


def imported_after(code: str) -> list[str]:
    probe = f"import sys, json\n{code}\nprint(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in " \
            f"{sorted({name.split('.')[0] for name in HEAVY})!r})))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=dict(os.environ),
                            timeout=300)
    assert result.returncode == 0, result.stderr
    loaded = set(json.loads(result.stdout.splitlines()[-1]))
    return sorted(name for name in HEAVY if name in loaded)


def test_importing_the_engine_imports_nothing_heavy():
    assert imported_after("import shiftmass.simulation.engine") == []


def test_one_sphere_sample_needs_no_plotting_cluster_or_dataframe_module():
    """Building and running sample 0 of the quick sphere example (no magnetic field needed)."""
    code = ("from shiftmass.simulation.engine import build_sample\n"
            "from shiftmass.simulation.scenario import load_scenario\n"
            f"build_sample(load_scenario({str(EXAMPLE)!r}), 0).simulate()")
    assert imported_after(code) == []


def test_only_the_declared_environment_channels_are_evaluated():
    """The IGRF field is evaluated for the magnetorquer CubeSat (plant and LQR magnetometer declare it) and
    left NaN (never silently zero) for the sphere, whose plant and controller do not read it."""
    import numpy as np

    from shiftmass.simulation.engine import build_sample, required_channels
    from shiftmass.simulation.scenario import load_scenario, with_overrides

    short = {"orbit.duration_s": 120.0}
    sphere = with_overrides(load_scenario(EXAMPLE), short)
    cubesat = with_overrides(load_scenario(EXAMPLE.with_name("lqr_cubesat.toml")), short)
    assert required_channels(sphere) == frozenset()
    assert required_channels(cubesat) == frozenset({"magnetic_field"})
    sphere_nav = build_sample(sphere, 0).navigation.coefficients  # channels [r, v, B]
    assert np.isfinite(sphere_nav[:, :6]).all() and np.isnan(sphere_nav[:, 6:]).all()
    cubesat_run = build_sample(cubesat, 0)
    assert np.isfinite(cubesat_run.navigation.coefficients).all() and np.isfinite(cubesat_run.truth.coefficients).all()
