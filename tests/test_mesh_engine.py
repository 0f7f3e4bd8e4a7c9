"""Mesh host in the engine: a box-shaped mesh flies like the box host (the database in the loop against the
exact panel sum), and the 6U example scenario validates."""

from __future__ import annotations

import dataclasses
import math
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


QF_MAGNETORQUERS = {"kind": "quaternion_feedback", "rate_hz": 1.0, "roll_actuator": "magnetorquers"}


def _box_and_mesh(folder: Path, orbits: float, dispersions: dict, controller: dict | None = None,
                  output_interval_s: float | None = None):
    """The CubeSat example as a box host and as a box-shaped mesh host (same mass model), optionally with
    another controller and output interval."""
    document = tomllib.loads((EXAMPLES / "lqr_cubesat.toml").read_text())
    document["orbit"]["duration_orbits"] = orbits
    document["dispersions"] = dispersions
    if controller is not None:
        document["controller"] = controller
    if output_interval_s is not None:
        document["outputs"] = {"interval_s": output_interval_s}
    box_file = _write(document, folder / "box.toml")
    trimesh.creation.box(document["host"]["size_m"]).export(folder / "cubesat.obj")
    host = document["host"]
    document["host"] = {"kind": "mesh", "mesh_file": "cubesat.obj", "mass_kg": host["mass_kg"],
                        "inertia_kg_m2": host["inertia_kg_m2"], "com_m": host["com_offset_m"]}
    mesh_file = _write(document, folder / "mesh.toml")
    return load_scenario(box_file), load_scenario(mesh_file)


@pytest.fixture(scope="module")
def box_and_mesh(tmp_path_factory):
    return _box_and_mesh(tmp_path_factory.mktemp("mesh_host"), 0.25,
                         {"initial_attitude": "uniform_so3", "initial_rate_deg_s": 0.3})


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


def _tilted_draw(scenario, angle_deg: float, axis):
    """Sample 0 of ``scenario`` started ``angle_deg`` off the orbit frame about ``axis``, at rest in it."""
    from shiftmass.simulation.dispersions import draw_sample

    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = 0.5 * math.radians(angle_deg)
    q_ob = (math.cos(half), *(math.sin(half) * axis))
    return dataclasses.replace(draw_sample(scenario, 0), q_OB=q_ob, initial_rate_rad_s=(0.0, 0.0, 0.0))


def test_box_shaped_mesh_under_quaternion_feedback_flies_like_the_box_host(tmp_path):
    box, mesh = _box_and_mesh(tmp_path, 1.0, {}, QF_MAGNETORQUERS, output_interval_s=10.0)
    runs = [engine.build_sample(scenario, 0, draw=_tilted_draw(scenario, 25.0, (0.3, -0.5, 0.8)))
            for scenario in (box, mesh)]
    # each host's design takes its estimate from its plant: the box centre, the mesh's equivalent centre;
    # both command the dipole of the plant's magnetorquers
    np.testing.assert_array_equal(runs[0].controller.centre, runs[0].plant.centre)
    np.testing.assert_array_equal(runs[1].controller.centre, runs[1].plant.centre)
    assert runs[0].controller.dipole_command and runs[1].controller.dipole_command
    same_controller = dataclasses.replace(runs[1], controller=runs[0].controller)
    nudged = runs[0].initial_state.copy()
    nudged[4] += 1e-12  # rad/s
    box_nudged = dataclasses.replace(runs[0], initial_state=nudged)
    results = [result_dataset(run.plant, run.simulate()) for run in (runs[0], same_controller, runs[1], box_nudged)]
    assert [r.attrs["status"] for r in results] == [0, 0, 0, 0]
    box_euler, mesh_euler, own_euler, nudged_euler = (np.degrees(r.euler.values) for r in results)
    times = results[0].time.values
    early = times <= 60.0
    gap_early = np.abs(mesh_euler - box_euler)[early].max()
    moved = np.abs(box_euler[early] - box_euler[0]).max()
    nudged_gap = np.abs(nudged_euler - box_euler).max()
    quarter = len(times) // 4
    settled = [np.abs(e[-quarter:]).max() for e in (box_euler, mesh_euler, own_euler)]
    means = [e[-quarter:].mean(axis=0) for e in (box_euler, own_euler)]
    print(f"QF box vs box-shaped mesh, same controller: {gap_early:.2g} deg apart over the first 60 s (the box "
          f"turns {moved:.3g} deg); a 1e-12 rad/s nudge of the box host alone ends {nudged_gap:.2g} deg apart; "
          f"settled to {settled[0]:.3g} (box) / {settled[1]:.3g} (mesh) / {settled[2]:.3g} (mesh, own design) deg "
          f"from 25 deg; last-quarter means box {means[0].round(2)}, mesh own {means[1].round(2)} deg")
    # the same quaternion feedback on both plants: apart only by the database's interpolation error while the
    # loop is smooth; then the steering switches (masses at their speed and travel limits) and amplifies any
    # difference, as the nudge shows, so the rest is compared by where each settles
    assert moved > 0.5 and gap_early < 2e-3
    assert max(settled) < 3.0
    np.testing.assert_allclose(means[1], means[0], atol=1.0)


def test_six_u_example_holds_attitude_under_quaternion_feedback(tmp_path):
    # the 6U weathervanes strongly (swept panels: centre of pressure ~10 cm behind the CoM); the feedback
    # linearisation of Eq. (43) cancels that aerodynamic spring, so the masses (2 mm of CoM authority) would
    # have to rebuild (w_cl/w_n)^2 - 1 of it: at w_cl = w_n they only damp (docs/engine.md)
    document = tomllib.loads((EXAMPLES / "mesh_6u.toml").read_text())
    document["host"]["mesh_file"] = str(EXAMPLES / "mesh_6u" / "six_u.stl")
    document["orbit"]["duration_orbits"] = 3.0
    lqr = load_scenario(_write(document, tmp_path / "lqr.toml"))
    document["controller"] = dict(QF_MAGNETORQUERS, bandwidth_factor=1.0)
    qf = load_scenario(_write(document, tmp_path / "qf.toml"))
    results = [engine.simulate_sample(scenario, 0) for scenario in (qf, lqr)]
    assert [r.attrs["status"] for r in results] == [0, 0]  # the LQR for reference (still settling here)
    euler = [np.degrees(r.euler.values) for r in results]
    last = [e[-len(e) // 3:] for e in euler]  # the third orbit
    print(f"6U, random start {np.abs(euler[0][0]).max():.3g} deg: third orbit max |roll, pitch, yaw| "
          f"{np.abs(last[0]).max(axis=0).round(2)} deg under QF, {np.abs(last[1]).max(axis=0).round(2)} deg under "
          "the example's LQR")
    assert np.abs(euler[0][0]).max() > 60.0
    assert np.abs(last[0]).max() < 8.0


def test_python_controller_with_quaternion_feedback_parameters_flies_a_mesh_host(tmp_path, monkeypatch):
    # the worked Python example of the quaternion feedback, handed the compiled design's parameters (roll
    # actuator "none" on a mesh host), gives the compiled kernel's trajectory
    monkeypatch.syspath_prepend(str(EXAMPLES / "controllers"))
    _, compiled = _box_and_mesh(tmp_path, 0.1, {"initial_attitude": "uniform_so3"},
                                {"kind": "quaternion_feedback", "rate_hz": 1.0, "roll_actuator": "none"})
    _, python = _box_and_mesh(tmp_path, 0.1, {"initial_attitude": "uniform_so3"},
                              {"kind": "python", "rate_hz": 1.0, "function": "qf_python:step",
                               "parameters_from": "quaternion_feedback"})
    results = [engine.simulate_sample(scenario, 0) for scenario in (compiled, python)]
    assert [r.attrs["status"] for r in results] == [0, 0]
    np.testing.assert_allclose(results[1].euler.values, results[0].euler.values, rtol=0, atol=1e-9)
    np.testing.assert_allclose(results[1].travel.values, results[0].travel.values, rtol=0, atol=1e-12)


@pytest.mark.parametrize("controller, key, phrase", [
    ({"kind": "quaternion_feedback"}, "controller.roll_actuator", "ideal roll torquer exists on the sphere plant only"),
    ({"kind": "pid_yaw"}, "controller.kind", "1-DOF yaw model of a spherical host"),
])
def test_controllers_a_mesh_host_cannot_fly_are_named_with_the_reason(tmp_path, controller, key, phrase):
    document = tomllib.loads((EXAMPLES / "mesh_6u.toml").read_text())
    document["host"]["mesh_file"] = str(EXAMPLES / "mesh_6u" / "six_u.stl")
    document["controller"] = controller
    with pytest.raises(ScenarioError, match=f"{key}.*{phrase}"):
        load_scenario(_write(document, tmp_path / "bad.toml"))


def test_dispersed_mesh_campaign_under_quaternion_feedback_is_the_same_in_worker_processes(tmp_path):
    from campaign_support import assert_bit_identical

    from shiftmass.simulation.campaign import load_campaign, run_campaign
    from shiftmass.simulation.scenario import with_overrides

    dispersions = {
        "accommodation": {"distribution": "uniform", "low": 0.8, "high": 1.0},
        "initial_attitude": "uniform_so3", "initial_rate_deg_s": 0.2,
        "density_scale": {"distribution": "lognormal", "median": 1.0, "sigma": 0.15},
        "com_offset_m": {"distribution": "normal", "mean": 0.0, "std": 1e-3},
        "inertia_error": {"distribution": "normal", "mean": 0.0, "std": 0.05},
        "axis_misalignment_deg": {"distribution": "uniform", "low": 0.0, "high": 2.0},
        "residual_dipole_am2": {"distribution": "normal", "mean": 0.0, "std": 1e-3},
    }
    _, mesh = _box_and_mesh(tmp_path, 0.02, dispersions, QF_MAGNETORQUERS)
    mesh = with_overrides(mesh, {"campaign.samples": 2, "campaign.batch_size": 1, "environment.wind": "corotation"})
    serial = load_campaign(run_campaign(mesh, tmp_path / "serial", "serial", progress=False), lazy=False)
    processes = load_campaign(run_campaign(mesh, tmp_path / "processes", "processes", workers=2, progress=False),
                              lazy=False)
    assert_bit_identical(serial, processes)
    assert serial["sample"].values.tolist() == [0, 1]
    # every sample flew its own draw of the truth (CoM offset moves the mesh in B0, σ_a its re-emission)
    offsets = serial["draw_com_offset_m"].values
    assert np.unique(offsets[:, 0]).size == 2 and np.unique(serial["draw_accommodation"].values).size == 2
    assert np.all(serial["status"].values == 0)


def test_database_contraction_reused_over_track_intervals_keeps_the_six_u_trajectory():
    # the plant contracts the database stencil with the four cubic coefficients of the term weights' spline
    # once per (track interval, stencil); the second formulation (tests/mesh_reference_plant.py) evaluates the
    # weights at every derivative and contracts afresh, as the plant did before: same loads up to the order
    # of the sums, so the 4-orbit closed loop of the example (LQR, masses at their limits part of the time)
    # must stay together far below any physical meaning (measured 6e-14 rad; the
    # reference flies the trajectory of the code before the change bit for bit)
    import mesh_reference_plant

    from shiftmass.simulation.mesh_host import MeshPlant

    @dataclasses.dataclass(frozen=True)
    class ReferencePlant(MeshPlant):
        derivative = staticmethod(mesh_reference_plant.derivative)

        def parameters(self, truth=None):
            p = super().parameters(truth)
            return p + mesh_reference_plant.reference_scratch(p[26])

    run = engine.build_sample(load_scenario(EXAMPLES / "mesh_6u.toml"), 0)
    assert run.schedule.duration >= 4 * 5300.0  # 4 orbits at 300 km
    reference = dataclasses.replace(run, plant=ReferencePlant(**{field.name: getattr(run.plant, field.name)
                                                                  for field in dataclasses.fields(run.plant)}))
    results = [result_dataset(r.plant, r.simulate()) for r in (run, reference)]
    assert [r.attrs["status"] for r in results] == [0, 0]
    gap = np.abs(results[0].euler.values - results[1].euler.values).max()
    travel_gap = np.abs(results[0].travel.values - results[1].travel.values).max()
    moved = np.abs(results[1].euler.values - results[1].euler.values[0]).max()
    print(f"6U, 4 orbits: attitude {gap:.2g} rad, travels {travel_gap:.2g} m from the per-time contraction (the "
          f"attitude moves {moved:.3g} rad)")
    assert moved > 0.1 and gap <= 1e-9 and travel_gap <= 1e-9
