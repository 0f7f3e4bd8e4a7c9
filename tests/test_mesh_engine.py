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


def test_host_components_give_mass_com_and_inertia(tmp_path):
    from shiftmass.models.mass_components import Component, combine

    document = tomllib.loads((EXAMPLES / "mesh_6u.toml").read_text())
    host = document["host"]
    for key in ("mass_kg", "inertia_kg_m2", "com_m"):
        del host[key]
    host["mesh_file"] = str(EXAMPLES / "mesh_6u" / "six_u.stl")
    trimesh.creation.box((0.004, 0.3, 0.2)).export(tmp_path / "panel.stl")
    host["components"] = [
        {"kind": "box", "name": "bus", "size_m": [0.34, 0.226, 0.1], "mass_kg": 6.0},
        {"kind": "box", "name": "battery", "size_m": [0.2, 0.15, 0.03], "mass_kg": 1.0, "position_m": [0.0, 0.0, 0.03]},
        {"kind": "cylinder", "name": "wheel", "radius_m": 0.03, "length_m": 0.02, "density_kg_m3": 7800.0,
         "position_m": [0.1, 0.0, 0.0], "orientation_deg": [0.0, 90.0, 0.0]},
        {"kind": "point", "name": "radio", "mass_kg": 0.2, "position_m": [-0.1, 0.05, -0.02]},
        {"kind": "mesh", "name": "panel", "mesh_file": "panel.stl", "mass_kg": 0.35, "position_m": [-0.25, 0.2, 0.0],
         "orientation_deg": [30.0, 0.0, 20.0]},
    ]
    lines = (_write(document, tmp_path / "components.toml").read_text()
             .replace("components = [", "components_inline = ["))
    # write [[host.components]] tables the way a user would
    tables = "\n".join("[[host.components]]\n" + "\n".join(f"{k} = {_toml(v)}" for k, v in entry.items())
                       for entry in host["components"])
    lines = "\n".join(line for line in lines.splitlines() if not line.startswith("components_inline"))
    head, tail = lines.split("[[masses]]", 1)
    path = tmp_path / "components.toml"
    path.write_text(head + tables + "\n\n[[masses]]" + tail)
    scenario = load_scenario(path)
    from shiftmass.models.aero.mesh import load_mesh

    expected = combine([
        Component("box", size=(0.34, 0.226, 0.1), mass=6.0),
        Component("box", size=(0.2, 0.15, 0.03), mass=1.0, position=(0.0, 0.0, 0.03)),
        Component("cylinder", radius=0.03, length=0.02, density=7800.0, position=(0.1, 0.0, 0.0),
                  orientation_deg=(0.0, 90.0, 0.0)),
        Component("point", mass=0.2, position=(-0.1, 0.05, -0.02)),
        Component("mesh", mass=0.35, mesh=load_mesh(tmp_path / "panel.stl"), position=(-0.25, 0.2, 0.0),
                  orientation_deg=(30.0, 0.0, 20.0))])
    assert scenario.host.mass == pytest.approx(expected.mass, rel=1e-12)
    np.testing.assert_allclose(scenario.host.com, expected.com, atol=1e-15)
    np.testing.assert_allclose(np.array(scenario.host.inertia), expected.inertia, rtol=1e-12, atol=1e-15)
    # both ways at once is one clear problem
    text = path.read_text().replace('kind = "mesh"\n', 'kind = "mesh"\nmass_kg = 7.0\n', 1)
    path.write_text(text)
    with pytest.raises(ScenarioError, match="host.mass_kg = 7.*not both"):
        load_scenario(path)
