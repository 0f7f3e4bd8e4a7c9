"""The sample path imports only what a run needs: importing the engine (and building and running one
sample of a sphere scenario) pulls in no plotting, cluster, dataframe, control-design or analysis module, nor the mesh host's."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quick_sphere.toml"
HEAVY = ("matplotlib", "dask", "distributed", "pandas", "control", "xarray", "shiftmass.analyses", "shiftmass.cli",
         "rich", "ppigrf", "scipy.signal", "scipy.stats", "scipy.integrate", "trimesh",
         "shiftmass.simulation.mesh_host", "shiftmass.models.aero.mesh")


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


def test_importing_the_engine_leaves_scipy_special_for_the_first_draw():
    """scipy.special (≈ 0.2 s to import) is needed for drawing samples, not for importing the engine."""
    probe = ("import sys, json\nimport shiftmass.simulation.engine\n"
             "print(json.dumps('scipy.special' in sys.modules))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=dict(os.environ),
                            timeout=300)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) is False


def test_a_batch_is_built_and_written_without_dask_and_to_the_same_bytes(tmp_path):
    """In a process that has not imported Dask, a batch is assembled and written as netCDF without xarray
    importing dask.array or distributed to probe for them, and the file has the same bytes as one written
    where both are imported (this test process)."""
    import dask.array  # noqa: F401
    import distributed  # noqa: F401

    from shiftmass.simulation.campaign import simulate_batch
    from shiftmass.simulation.scenario import load_scenario, with_overrides
    from shiftmass.simulation.storage import CampaignStore, batch_checksum

    overrides = {"orbit.duration_s": 600.0}
    code = ("import sys, json\n"
            "from shiftmass.simulation.campaign import simulate_batch\n"
            "from shiftmass.simulation.scenario import load_scenario, with_overrides\n"
            "from shiftmass.simulation.storage import CampaignStore\n"
            f"scenario = with_overrides(load_scenario({str(EXAMPLE)!r}), {overrides!r})\n"
            f"CampaignStore({str(tmp_path / 'fresh')!r}).write_batch(0, simulate_batch(scenario, 0, 2))\n"
            "print(json.dumps(sorted(m for m in ('dask.array', 'distributed') if m in sys.modules)))")
    (tmp_path / "fresh" / "batches").mkdir(parents=True)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ),
                            timeout=300)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) == []
    (tmp_path / "here" / "batches").mkdir(parents=True)
    scenario = with_overrides(load_scenario(EXAMPLE), overrides)
    here = CampaignStore(tmp_path / "here").write_batch(0, simulate_batch(scenario, 0, 2))
    assert batch_checksum(here) == batch_checksum(tmp_path / "fresh" / "batches" / here.name)


def test_the_worker_preload_imports_cleanly_without_xarray_pandas_or_scipy_special():
    """What the forkserver imports for every local worker: it must import (a failure there breaks every
    multi-worker campaign) and stay lean — workers write plain-array batches (no xarray, pandas or Dask) and
    draw samples with the standard library's normal quantile (no scipy.special)."""
    probe = ("import sys, json\nimport shiftmass.simulation.worker_preload\n"
             "print(json.dumps(sorted(m for m in ('xarray', 'pandas', 'dask', 'scipy.special') if m in sys.modules)))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=dict(os.environ),
                            timeout=300)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) == []


def test_loading_scenarios_and_the_size_estimate_need_no_numba():
    """Paths that run no compiled loop stay free of numba's start-up (≈ 0.6 s): loading a scenario (also one with
    a ``[wheels]`` section) and the linear size estimate with its HWM14 nominal flow."""
    root = Path(__file__).resolve().parents[1]
    probe = ("import sys, json\n"
             "from shiftmass.simulation.scenario import load_scenario\n"
             f"load_scenario({str(root / 'examples' / 'wheels_sphere_masses_unloading.toml')!r})\n"
             "from shiftmass.cli.main import main\n"
             f"main(['size', {str(root / 'examples' / 'pid_yaw_sphere.toml')!r}, '--estimate', '--json'])\n"
             "print(json.dumps('numba' in sys.modules))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=dict(os.environ),
                            timeout=300)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) is False
