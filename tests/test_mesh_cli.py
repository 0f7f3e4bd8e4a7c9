"""``shiftmass aero build`` / ``aero figure``: a database from a mesh file; bad meshes exit 2 with one message."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
import xarray as xr

from shiftmass.cli.main import main
from shiftmass.models.aero.mesh_database import MeshDatabase
from test_mesh_aero import _bad_meshes


def test_bad_meshes_exit_2_with_one_message(tmp_path, capsys):
    cases = dict(_bad_meshes(tmp_path))
    cases["missing file"] = (tmp_path / "nothere.stl", "does not exist", "nothere.stl")
    for label, (path, phrase, where) in cases.items():
        assert main(["aero", "build", str(path), "--out", str(tmp_path / "db.nc")]) == 2, label
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and phrase in err[0] and where in err[0] and str(path) in err[0], (label, err)
    assert not (tmp_path / "db.nc").exists()


def test_build_and_figure_from_an_obj_in_millimetres(tmp_path, capsys):
    shape = trimesh.creation.box((340.0, 100.0, 200.0))  # mm
    path = tmp_path / "bus.obj"
    shape.export(path)
    materials = tmp_path / "materials.toml"
    materials.write_text('[materials."*"]\naccommodation = 0.8\nwall_temperature_k = 320.0\n')
    out = tmp_path / "bus.nc"
    assert main(["aero", "build", str(path), "--out", str(out), "--unit", "mm", "--step-deg", "15",
                 "--materials", str(materials)]) == 0
    db = MeshDatabase.load(out)
    assert db.values.shape[1:3] == (24, 13)
    assert db.part_materials[0].accommodation == 0.8 and db.part_materials[0].wall_temperature == 320.0
    with xr.open_dataset(out, engine="h5netcdf") as data:
        assert len(data.attrs["mesh_sha256"]) == 64 and data.attrs["mesh_convex"] == 1
    # end-on drag of the 0.1 x 0.2 m face at a node: the pure-O Sentman panel load (speed-ratio node 0)
    force = db.values[0, 12, 6, 0, :3] + 0.2 * db.values[0, 12, 6, 1, :3]
    assert force[0] < 0 and abs(force[1]) < 1e-12 * abs(force[0]) and abs(force[2]) < 1e-12 * abs(force[0])
    capsys.readouterr()
    assert main(["aero", "figure", str(out), "--com=0.01,0,0", "--out", str(tmp_path / "figs")]) == 0
    written = capsys.readouterr().out.split()
    assert any(name.endswith(".png") for name in written) and any(name.endswith(".nc") for name in written)
    with xr.open_dataset(tmp_path / "figs" / "bus_figures.nc", engine="h5netcdf") as data:
        # a box with the CoM ahead of its centre weathervanes: stable in pitch and yaw
        assert float(data.c_m_alpha) < 0.0 and float(data.c_n_beta) > 0.0
        assert np.all(np.isfinite(data.drag_coefficient.values))
