"""Campaign directories: manifest, atomic batches, resume, identity checks, lock."""

from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest
import xarray as xr

from campaign_support import assert_bit_identical, quick_scenario
from shiftmass.simulation.campaign import assemble_batch, campaign_plan, load_campaign, run_campaign
from shiftmass.simulation.engine import simulate_sample
from shiftmass.simulation.storage import (CampaignBusyError, CampaignMismatchError, CampaignStore, check_directory,
                                          open_store)


@pytest.fixture(scope="module")
def scenario():
    return quick_scenario(samples=5, batch_size=2)


@pytest.fixture(scope="module")
def campaign(scenario, tmp_path_factory):
    """A complete campaign directory (3 batches) and its results."""
    out = run_campaign(scenario, tmp_path_factory.mktemp("storage") / "campaign", "serial", progress=False)
    return out, load_campaign(out, lazy=False)


def test_campaign_directory_layout_and_manifest(campaign, scenario):
    out, results = campaign
    assert sorted(p.name for p in (out / "batches").iterdir()) == [f"batch-00000{k}.nc" for k in range(3)]
    manifest = json.loads((out / "campaign.json").read_text())
    identity = manifest["identity"]
    assert identity["scenario_hash"] == campaign_plan(scenario).scenario_hash
    assert (identity["seed"], identity["samples"], identity["batch_size"]) == (0, 5, 2)
    assert set(manifest["versions"]) == {"numpy", "numba", "xarray", "pymsis", "shiftmass"}
    assert re.fullmatch(r"[0-9a-f]{40}", manifest["git_revision"])  # the tests run in the git checkout
    assert manifest["started"] and manifest["completed"]
    assert (out / "scenario.toml").read_text() == scenario.to_toml()
    assert results["sample"].values.tolist() == [0, 1, 2, 3, 4]
    assert results.sizes["time"] > 2 and set(results["mass"].values) == {"pitch", "yaw"}


def test_batch_round_trip_is_bit_exact(scenario, tmp_path):
    samples = [simulate_sample(scenario, index) for index in (3, 4)]
    batch = assemble_batch(samples, np.array([3, 4]))
    batch["euler"][1, -3:] = np.nan  # as after a failure
    batch["reason"][1] = "non-finite state"
    store = CampaignStore(tmp_path)
    store.batch_dir.mkdir()
    store.write_batch(7, batch)
    assert store.completed_batches() == [7]
    assert_bit_identical(batch, store.read_batch(7))


def test_worker_write_is_refused_once_the_directory_holds_another_campaign(campaign):
    out, _ = campaign
    store = CampaignStore(out)
    batch = store.read_batch(0)
    with pytest.raises(CampaignMismatchError, match="now holds another campaign; batch 9 not written"):
        store.write_batch(9, batch, scenario_hash="0" * 64)
    assert store.completed_batches() == [0, 1, 2] and not list(store.batch_dir.glob("*.tmp"))


def partial_copy(out, copy, batches):
    """A campaign directory holding the manifest, the scenario and only the given batches of ``out`` (as after
    an interruption)."""
    (copy / "batches").mkdir(parents=True)
    for name in ("scenario.toml", "campaign.json"):
        (copy / name).write_bytes((out / name).read_bytes())
    for k in batches:
        name = f"batches/batch-{k:06d}.nc"
        (copy / name).write_bytes((out / name).read_bytes())
    return copy


def test_leftover_temporary_file_is_ignored_and_removed_on_resume(campaign, scenario, tmp_path):
    out, expected = campaign
    copy = partial_copy(out, tmp_path / "campaign", batches=(0,))
    # an interrupted atomic write of batch 1: a truncated file under its temporary name
    leftover = copy / "batches" / "batch-000001.nc.3f2a9c1b.tmp"
    leftover.write_bytes((out / "batches" / "batch-000001.nc").read_bytes()[:1000])
    assert CampaignStore(copy).completed_batches() == [0]
    with pytest.raises(ValueError, match="incomplete: 2 of 3 batches missing"):
        load_campaign(copy)
    run_campaign(scenario, copy, "serial", progress=False)
    assert not leftover.exists()
    assert CampaignStore(copy).completed_batches() == [0, 1, 2]
    assert_bit_identical(expected, load_campaign(copy))


def test_resume_computes_only_missing_batches(campaign, scenario, tmp_path):
    out, expected = campaign
    copy = partial_copy(out, tmp_path / "campaign", batches=(0, 2))
    before = {k: os.stat(copy / "batches" / f"batch-00000{k}.nc").st_mtime_ns for k in (0, 2)}
    run_campaign(scenario, copy, "serial", progress=False)
    after = {k: os.stat(copy / "batches" / f"batch-00000{k}.nc").st_mtime_ns for k in (0, 2)}
    assert before == after  # present batches untouched
    assert_bit_identical(expected, load_campaign(copy, lazy=False))


def test_campaign_of_another_scenario_is_refused_unless_overwrite(campaign, tmp_path):
    out, _ = campaign
    target = tmp_path / "campaign"
    target.mkdir()
    (target / "batches").mkdir()
    for path in [out / "scenario.toml", out / "campaign.json", *sorted((out / "batches").iterdir())]:
        (target / path.relative_to(out)).write_bytes(path.read_bytes())
    other = quick_scenario(samples=5, batch_size=2, **{"controller.damping": 0.9})
    listing = sorted(str(p) for p in target.rglob("*"))
    with pytest.raises(CampaignMismatchError, match="scenario_hash: stored .* requested .*--overwrite"):
        run_campaign(other, target, "serial", progress=False)
    assert sorted(str(p) for p in target.rglob("*")) == listing  # nothing written
    more = quick_scenario(samples=6, batch_size=2)
    with pytest.raises(CampaignMismatchError, match="samples: stored 5, requested 6"):
        check_directory(target, campaign_plan(more))
    run_campaign(other, target, "serial", progress=False, overwrite=True)
    assert "damping = 0.9" in (target / "scenario.toml").read_text()
    assert load_campaign(target)["sample"].values.tolist() == [0, 1, 2, 3, 4]


def test_non_campaign_directory_is_refused_and_left_alone(scenario, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    for overwrite in (False, True):
        with pytest.raises(ValueError, match="is not a campaign directory"):
            run_campaign(scenario, tmp_path, "serial", progress=False, overwrite=overwrite)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_second_writer_is_locked_out(scenario, tmp_path):
    plan = campaign_plan(scenario)
    with open_store(tmp_path / "campaign", plan, scenario.to_toml()):
        with pytest.raises(CampaignBusyError, match="another shiftmass process"):
            open_store(tmp_path / "campaign", plan, scenario.to_toml())
    open_store(tmp_path / "campaign", plan, scenario.to_toml()).close()  # released


def test_zarr_campaign_holds_the_same_results_and_resumes(tmp_path):
    """campaign.format = "zarr": one Zarr store per batch, the same numbers as netCDF, atomic and resumable."""
    netcdf = quick_scenario(samples=4, batch_size=2)
    zarr = quick_scenario(samples=4, batch_size=2, **{"campaign.format": "zarr"})
    run_campaign(netcdf, tmp_path / "netcdf", "serial", progress=False)
    root = run_campaign(zarr, tmp_path / "zarr", "serial", progress=False)
    stores = sorted(p.name for p in (root / "batches").iterdir())
    assert stores == ["batch-000000.zarr", "batch-000001.zarr"] and all((root / "batches" / n).is_dir() for n in stores)
    expected = load_campaign(tmp_path / "netcdf", lazy=False)
    for lazy in (False, True):
        loaded = load_campaign(root, lazy=lazy).load()
        for name in expected.data_vars:
            np.testing.assert_array_equal(loaded[name].values, expected[name].values)
    # an interrupted write leaves a temporary folder; a lost batch is recomputed on resume, nothing else
    import shutil

    shutil.rmtree(root / "batches" / "batch-000001.zarr")
    (root / "batches" / "batch-000001.zarr.abc123.tmp").mkdir()
    kept = (root / "batches" / "batch-000000.zarr").stat().st_mtime_ns
    run_campaign(zarr, root, "serial", progress=False)
    assert sorted(p.name for p in (root / "batches").iterdir()) == stores
    assert (root / "batches" / "batch-000000.zarr").stat().st_mtime_ns == kept
    np.testing.assert_array_equal(load_campaign(root, lazy=False)["euler"].values, expected["euler"].values)

def test_netcdf_image_is_the_file_xarray_writes():
    """The batch writer (h5netcdf's own API, our encoding of booleans and text) gives back the dataset exactly
    (NaN, booleans, text, integer coordinates, attributes; no _FillValue on numbers) and the same HDF5 objects,
    dtypes and attributes as ``to_netcdf(engine="h5netcdf")``; so does a worker's batch of plain arrays."""
    import io

    import h5py

    from shiftmass.simulation.storage import netcdf_image

    data = xr.Dataset(
        {"euler": (("sample", "time", "axis"), np.arange(24.0).reshape(2, 4, 3), {"units": "rad"}),
         "failed": ("sample", np.array([True, False])),
         "reason": ("sample", np.array(["", "non-finite state"], dtype=object)),
         "stabilisation_time": ("sample", np.array([np.nan, 12.5]), {"units": "s"}),
         "draw_q_OB": (("sample", "draw_q_OB_component"), np.ones((2, 4)))},
        coords={"sample": np.array([4, 5], dtype=np.int64), "time": [0.0, 1.0, 2.0, 3.0],
                "axis": np.array(["roll", "pitch", "yaw"])},
        attrs={"scenario": "x", "threshold": 0.5})
    image = netcdf_image(data)
    back = xr.load_dataset(io.BytesIO(image), engine="h5netcdf")
    assert back.identical(data)
    reference = data.to_netcdf(engine="h5netcdf", encoding={name: {"_FillValue": None} for name in data.variables
                                                            if data[name].dtype.kind in "fiub"})

    def objects(content: bytes) -> dict:
        found = {}
        with h5py.File(io.BytesIO(content), "r") as file:
            file.visititems(lambda name, item: found.update({name: (
                str(item.dtype), item.shape,
                sorted((key, str(value)) for key, value in item.attrs.items()
                       if key not in ("DIMENSION_LIST", "REFERENCE_LIST")))}))
            found["/"] = sorted((key, str(value)) for key, value in file.attrs.items())
        return found

    ours, theirs = objects(image), objects(reference)
    assert ours == theirs
    assert not any("_FillValue" in str(attrs) for _, _, attrs in (v for k, v in ours.items() if k != "/"))
    # a worker's batch (plain arrays, no xarray): the same file as xarray writes of its dataset
    from shiftmass.simulation.batches import simulate_batch_arrays

    arrays = simulate_batch_arrays(quick_scenario(3, 3, **{"orbit.duration_s": 300.0}), 0, 3)
    dataset = arrays.to_dataset()
    worker = arrays.netcdf_image()
    assert xr.load_dataset(io.BytesIO(worker), engine="h5netcdf").identical(dataset)
    written = dataset.to_netcdf(engine="h5netcdf", encoding={name: {"_FillValue": None} for name in dataset.variables
                                                             if dataset[name].dtype.kind in "fiub"})
    assert objects(worker) == objects(written)


def test_the_writer_prefetch_imports_the_writer_libraries_once_in_the_background():
    """``storage.prefetch_writer`` (called by a worker before it simulates): in a fresh process it starts one
    background thread that imports h5py and h5netcdf, and a second call starts none."""
    import subprocess
    import sys

    probe = ("import sys, threading\n"
             "from shiftmass.simulation import storage\n"
             "assert 'h5netcdf' not in sys.modules\n"
             "storage.prefetch_writer(); storage.prefetch_writer()\n"
             "threads = [t for t in threading.enumerate() if t.name == 'shiftmass-prefetch-writer']\n"
             "assert len(threads) <= 1, threads\n"
             "for t in threads: t.join(60)\n"
             "print(all(name in sys.modules for name in storage.WRITER_MODULES))\n")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
