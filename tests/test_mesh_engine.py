"""Mesh host in the engine: a box-shaped mesh flies like the box host (the database in the loop against the
exact panel sum), and the 6U example scenario validates."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest
import trimesh

from shiftmass.simulation import engine
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.scenario import ScenarioError, load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _toml(value) -> str:
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _write(document: dict, path: Path) -> Path:
    lines = []
    for section, table in document.items():
        for entry in table if isinstance(table, list) else [table]:
            lines.append(f"[[{section}]]" if isinstance(table, list) else f"[{section}]")
            lines.extend(f"{key} = {_toml(value)}" for key, value in entry.items())
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def box_and_mesh(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mesh_host")
    document = tomllib.loads((EXAMPLES / "lqr_cubesat.toml").read_text())
    document["orbit"]["duration_orbits"] = 0.25
    document["dispersions"] = {"initial_attitude": "uniform_so3", "initial_rate_deg_s": 0.3}
    box_file = _write(document, folder / "box.toml")
    trimesh.creation.box(document["host"]["size_m"]).export(folder / "cubesat.obj")
    host = document["host"]
    document["host"] = {"kind": "mesh", "mesh_file": "cubesat.obj", "mass_kg": host["mass_kg"],
                        "inertia_kg_m2": host["inertia_kg_m2"], "com_m": host["com_offset_m"]}
    mesh_file = _write(document, folder / "mesh.toml")
    return load_scenario(box_file), load_scenario(mesh_file)


def test_box_shaped_mesh_flies_like_the_box_host(box_and_mesh):
    box, mesh = box_and_mesh
    runs = [engine.build_sample(scenario, 0) for scenario in (box, mesh)]
    # the controller's estimate of the mesh: the box's projected areas; the equivalent centre lies on the
    # box's drag line (y, z) and, from the Sentman pitch/yaw stiffness (side-face lift included), 2.2 mm
    # further aft than the geometric centre the box host's estimate uses
    np.testing.assert_allclose(runs[1].plant.face_areas, runs[0].plant.face_areas, rtol=1e-12)
    np.testing.assert_allclose(runs[1].plant.centre[1:], runs[0].plant.centre[1:], atol=2e-6)
    assert -0.004 < runs[1].plant.centre[0] - runs[0].plant.centre[0] < 0.0
    # the same controller (the box host's) on both plants: only the plant aerodynamics differ
    same_controller = dataclasses.replace(runs[1], controller=runs[0].controller)
    results = [result_dataset(run.plant, run.simulate()) for run in (runs[0], same_controller)]
    assert [r.attrs["status"] for r in results] == [0, 0]
    torque_box, torque_mesh = (r.aero_torque.values for r in results)
    scale = np.abs(torque_box).max()
    # first row: same state, same air; the database (5 deg, smooth for a convex box) vs the exact panel sum
    assert np.abs(torque_mesh[0] - torque_box[0]).max() <= 2e-3 * scale
    # a quarter orbit of closed loop: the attitudes stay together (interpolation error only)
    gap = np.degrees(np.abs(results[1].euler.values - results[0].euler.values).max())
    print(f"box vs box-shaped mesh, same controller: max attitude difference {gap:.3g} deg over 0.25 orbit")
    assert gap < 0.01


def test_example_mesh_scenario_validates_and_bad_mesh_paths_are_named(tmp_path):
    scenario = load_scenario(EXAMPLES / "mesh_6u.toml")
    assert scenario.host.mesh_file.endswith("six_u.stl") and Path(scenario.host.mesh_file).is_absolute()
    document = tomllib.loads((EXAMPLES / "mesh_6u.toml").read_text())
    document["host"]["mesh_file"] = "nothere.stl"
    with pytest.raises(ScenarioError, match="host.mesh_file.*nothere.stl does not exist"):
        load_scenario(_write(document, tmp_path / "bad.toml"))
    document["host"]["mesh_file"] = str(EXAMPLES / "mesh_6u" / "six_u.stl")
    document["host"]["mesh_unit"] = "km"
    with pytest.raises(ScenarioError, match="spans"):
        load_scenario(_write(document, tmp_path / "km.toml"))
