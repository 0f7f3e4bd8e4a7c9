"""A user who has only the package: with HOME and XDG_CACHE_HOME pointing at an empty folder and
SHIFTMASS_DATA_DIR unset (so the HWM14 files come from the package itself), every figure (``--quick``) and
every example scenario (1 sample, a short orbit) runs through the CLI."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

from campaign_support import REPO
from shiftmass.analyses.registry import FIGURES

EXAMPLES = sorted((REPO / "examples").glob("*.toml"))
SHORT = {"orbit.duration_orbits": 0.2, "campaign.samples": 1, "campaign.batch_size": 1}

SCRIPT = """
import sys
from pathlib import Path
from shiftmass.cli.main import main
from shiftmass.simulation.scenario import load_scenario, with_overrides

out, short = Path(sys.argv[1]), eval(sys.argv[2])
for name in sys.argv[3].split(","):
    code = main(["figure", name, "--quick", "--out", str(out / "figures")])
    print(f"figure {name}: {code}", flush=True)
    assert code == 0, name
for example in sys.argv[4].split(","):
    scenario = with_overrides(load_scenario(example), short)
    path = out / Path(example).name
    path.write_text(scenario.to_toml())
    code = main(["run", str(path), "--out", str(out / "runs" / path.stem), "--executor", "serial", "--quiet"])
    print(f"run {path.name}: {code}", flush=True)
    assert code == 0, example
    assert main(["summary", str(out / "runs" / path.stem)]) == 0
"""


@pytest.mark.slow
def test_every_figure_and_example_runs_with_only_the_package(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    environment = {key: value for key, value in os.environ.items() if key != "SHIFTMASS_DATA_DIR"}
    environment.update(HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"), MPLCONFIGDIR=str(home / ".mpl"))
    examples = tmp_path / "examples"  # a copy: the mesh example caches its aerodynamic database beside the mesh
    shutil.copytree(REPO / "examples", examples)
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path / "out"), repr(SHORT), ",".join(sorted(FIGURES)),
                           ",".join(str(examples / path.name) for path in EXAMPLES)], cwd=home, env=environment,
                          capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    for name in FIGURES:
        assert f"figure {name}: 0" in done.stdout
    for path in EXAMPLES:
        assert f"run {path.name}: 0" in done.stdout
    pngs = list((tmp_path / "out" / "figures").glob("*.png"))
    assert len(pngs) >= len(FIGURES)
    assert not (home / ".cache").exists() or not any((home / ".cache").rglob("hwm*")), "data copied to the cache"
