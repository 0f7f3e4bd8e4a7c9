"""Campaign directories: the resolved scenario, a manifest, and results in completed batches.

Layout of a campaign directory::

    scenario.toml          the resolved scenario (``Scenario.to_toml()``: every key, defaults filled)
    campaign.json          identity (format, scenario hash, seed, samples, batch size, metric settings),
                           package versions, git revision of the code, start and completion times (UTC),
                           and ``batches``: the size and sha256 of every committed batch
    batches/batch-000012.nc  one netCDF-4 file per completed batch (``campaign.format = "netcdf"``) or one
                           Zarr store ``batch-000012.zarr`` (``"zarr"``): samples × time (+ axis, mass) and
                           the per-sample metrics; batch k holds samples [k·batch_size, (k+1)·batch_size)

Every file is written atomically: to a temporary name in the same folder, flushed to disk (fsync), then
renamed over the final name (``os.replace``), so a batch is either complete or absent; a Zarr store is
written as a temporary folder and renamed the same way. Temporaries left by an interrupted write end in
``.tmp`` and are removed when the campaign is opened again.

A batch counts as completed once its checksum is recorded in the manifest (by the process holding the lock,
after the batch file is in place). Resuming verifies every recorded batch (size and sha256) and recomputes
the missing, truncated or altered ones, and any batch file that was never recorded; reading a campaign
(summary, load) verifies the batches it reads and names a damaged one with the command that repairs it. A lock
on ``.lock`` (POSIX ``flock``) keeps two runs from writing the same directory at once.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import subprocess
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # xarray is imported where a dataset is read or built: a worker writing batches never needs it
    import xarray as xr

FORMAT_VERSION = 1
SCENARIO_FILE = "scenario.toml"
MANIFEST_FILE = "campaign.json"
BATCH_DIR = "batches"
LOCK_FILE = ".lock"
TEMP_SUFFIX = ".tmp"
STORAGE_SUFFIXES = {"netcdf": ".nc", "zarr": ".zarr"}
ZARR_FORMAT = 2
"""Zarr stores are written in format 2, whose specification covers every data type stored (strings too)."""
BATCH_PATTERN = re.compile(r"^batch-(\d{6,})\.(nc|zarr)$")
VERSIONED_PACKAGES = ("numpy", "numba", "xarray", "pymsis", "shiftmass")
OWN_NAMES = {SCENARIO_FILE, MANIFEST_FILE, BATCH_DIR, LOCK_FILE}


class CampaignMismatchError(ValueError):
    """The directory holds a campaign of a different scenario or different campaign settings."""


class CampaignBusyError(ValueError):
    """Another process is writing to the campaign directory."""


class CampaignDamagedError(ValueError):
    """A batch of the campaign is missing, unreadable or does not match its recorded checksum."""


def batch_checksum(path: Path) -> dict:
    """``{"bytes": size, "sha256": hex}`` of a batch file, or of every file of a Zarr store (by relative
    path, in sorted order)."""
    import hashlib

    path = Path(path)
    digest = hashlib.sha256()
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    size = 0
    for item in files:
        if item != path:
            digest.update(item.relative_to(path).as_posix().encode() + b"\0")
        with open(item, "rb") as handle:
            while chunk := handle.read(1 << 20):
                digest.update(chunk)
                size += len(chunk)
    return {"bytes": size, "sha256": digest.hexdigest()}


@dataclass(frozen=True)
class CampaignPlan:
    """What defines a campaign's results: the scenario (by hash), the sample seed, the number of samples,
    how they are split into batches, the stabilisation threshold (rad) of the stored metrics, and the
    batch storage ("netcdf" or "zarr")."""

    scenario_hash: str
    seed: int
    samples: int
    batch_size: int
    stabilisation_threshold: float
    storage: str = "netcdf"

    def identity(self) -> dict:
        return {"format": FORMAT_VERSION, "scenario_hash": self.scenario_hash, "seed": int(self.seed),
                "samples": int(self.samples), "batch_size": int(self.batch_size),
                "stabilisation_threshold_rad": float(self.stabilisation_threshold), "storage": self.storage}

    @property
    def batch_count(self) -> int:
        return -(-self.samples // self.batch_size)

    def batch_range(self, number: int) -> tuple[int, int]:
        """Sample indices [start, stop) of batch ``number``."""
        start = number * self.batch_size
        return start, min(start + self.batch_size, self.samples)


class CampaignStore:
    """Reads and writes the files of one campaign directory (see the module docstring)."""

    def __init__(self, root: Path, storage: str | None = None) -> None:
        self.root = Path(root)
        self.batch_dir = self.root / BATCH_DIR
        self._lock = None
        self._storage = storage

    @property
    def storage(self) -> str:
        """Batch storage of this campaign: given, or read from its manifest ("netcdf" without one)."""
        if self._storage is None:
            manifest = self.root / MANIFEST_FILE
            self._storage = self.read_manifest()["identity"].get("storage", "netcdf") if manifest.is_file() else "netcdf"
        return self._storage

    def lock(self) -> None:
        """Take the exclusive writer lock (:class:`CampaignBusyError` if another process holds it)."""
        import fcntl

        handle = open(self.root / LOCK_FILE, "a")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise CampaignBusyError(f"another shiftmass process is writing to {self.root}") from None
        self._lock = handle

    def close(self) -> None:
        """Release the writer lock, if held."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def batch_path(self, number: int) -> Path:
        return self.batch_dir / f"batch-{number:06d}{STORAGE_SUFFIXES[self.storage]}"

    def present_batches(self) -> list[int]:
        """Numbers of the batch files present, sorted (recorded or not)."""
        if not self.batch_dir.is_dir():
            return []
        found = (BATCH_PATTERN.match(path.name) for path in self.batch_dir.iterdir())
        return sorted(int(match.group(1)) for match in found if match)

    def recorded_batches(self) -> dict[int, dict] | None:
        """{number: checksum} of the batches committed in the manifest (None without a manifest, or for a
        manifest written before checksums were recorded)."""
        if not (self.root / MANIFEST_FILE).is_file():
            return None
        recorded = self.read_manifest().get("batches")
        return None if recorded is None else {int(number): entry for number, entry in recorded.items()}

    def completed_batches(self) -> list[int]:
        """Numbers of the completed batches, sorted: recorded in the manifest and present (every batch file
        present when there is no record)."""
        present = self.present_batches()
        recorded = self.recorded_batches()
        return present if recorded is None else [number for number in present if number in recorded]

    def record_batch(self, number: int, checksum: dict) -> None:
        """Commit batch ``number``: record its checksum in the manifest (the lock holder only)."""
        manifest = self.read_manifest()
        manifest.setdefault("batches", {})[f"{number:06d}"] = checksum
        self.write_json(MANIFEST_FILE, manifest)

    def repair(self, plan: CampaignPlan) -> list[str]:
        """Verify every batch found against the manifest; delete (so that they are computed again) those
        that are missing, truncated, altered or were never recorded; returns one line per batch repaired."""
        manifest = self.read_manifest()
        recorded = manifest.get("batches")
        if recorded is None:  # a campaign from before checksums: adopt the batches that can be read
            recorded = {}
            for number in self.present_batches():
                try:
                    self.read_batch(number, [])
                except Exception:  # noqa: BLE001 - any unreadable file is recomputed
                    continue
                recorded[f"{number:06d}"] = batch_checksum(self.batch_path(number))
        problems, kept = [], {}
        present = set(self.present_batches())
        for key, entry in sorted(recorded.items()):
            number = int(key)
            path = self.batch_path(number)
            if number >= plan.batch_count:
                continue
            if number not in present:
                problems.append(f"batch {number} is missing ({path.name})")
                continue
            found = batch_checksum(path)
            if found["bytes"] != entry.get("bytes"):
                problems.append(f"batch {number} is truncated or damaged ({path.name}: {found['bytes']} bytes, "
                                f"recorded {entry.get('bytes')})")
            elif found["sha256"] != entry.get("sha256"):
                problems.append(f"batch {number} does not match its recorded checksum ({path.name})")
            else:
                kept[key] = entry
                continue
            _remove(path)
        for number in sorted(present):
            if f"{number:06d}" not in recorded and number < plan.batch_count:
                problems.append(f"batch {number} was written but never committed (an interrupted run)")
                _remove(self.batch_path(number))
        if problems or manifest.get("batches") is None:
            manifest["batches"] = kept
            if problems:
                manifest["completed"] = None
            self.write_json(MANIFEST_FILE, manifest)
        return problems

    def verified_batches(self) -> list[int]:
        """The completed batches after checking each against its recorded size and sha256
        (:class:`CampaignDamagedError`, naming the batch and the command that repairs it, if one fails)."""
        recorded = self.recorded_batches()
        if recorded is None:
            return self.completed_batches()
        numbers = []
        for number, entry in sorted(recorded.items()):
            path = self.batch_path(number)
            if not path.exists():
                raise self.damaged(number, "is missing")
            found = batch_checksum(path)
            if found["bytes"] != entry.get("bytes"):
                raise self.damaged(number, f"is truncated ({found['bytes']} bytes, recorded {entry.get('bytes')})")
            if found["sha256"] != entry.get("sha256"):
                raise self.damaged(number, "does not match its recorded sha256 checksum")
            numbers.append(number)
        return numbers

    def damaged(self, number: int, reason: str) -> CampaignDamagedError:
        """The error naming batch ``number`` and the command that recomputes it."""
        return CampaignDamagedError(f"{self.batch_path(number)} {reason}; run `shiftmass run "
                                    f"{self.root / SCENARIO_FILE} --out {self.root}{self.resume_options()}` to "
                                    "recompute the damaged batches")

    def resume_options(self) -> str:
        """Options of ``shiftmass run`` beyond the stored scenario that reproduce this campaign's identity."""
        import math

        try:
            threshold = self.read_manifest()["identity"]["stabilisation_threshold_rad"]
        except (OSError, ValueError, KeyError):
            return ""
        degrees = math.degrees(threshold)
        return "" if abs(degrees - 5.0) < 1e-12 else f" --stabilisation-deg {degrees:.17g}"

    def remove_temporary_files(self) -> int:
        """Delete leftovers of interrupted writes; returns how many were removed."""
        leftovers = [p for folder in (self.root, self.batch_dir) if folder.is_dir()
                     for p in folder.iterdir() if p.name.endswith(TEMP_SUFFIX)]
        for path in leftovers:
            _remove(path)
        return len(leftovers)

    def write_batch(self, number: int, batch, scenario_hash: str | None = None) -> Path:
        """Write one completed batch (an ``xr.Dataset``, or ``batches.BatchArrays``: no xarray needed for netCDF)
        atomically. With ``scenario_hash``, first check that the directory still holds that scenario's campaign
        (a worker finishing a task of an interrupted campaign must not write into a directory that has since
        been overwritten by another)."""
        if scenario_hash is not None:
            stored = self.read_manifest()["identity"]["scenario_hash"]
            if stored != scenario_hash:
                raise CampaignMismatchError(f"{self.root} now holds another campaign; batch {number} not written")
        from shiftmass.simulation.batches import BatchArrays

        path = self.batch_path(number)
        arrays = batch if isinstance(batch, BatchArrays) else None
        if self.storage == "zarr" and arrays is not None:
            batch = arrays.to_dataset()
        if self.storage == "zarr":
            encoding = {name: {"_FillValue": None} for name in list(batch.variables)
                        if batch[name].dtype.kind in "fiub"}
            _atomic_write_folder(path, lambda temporary: batch.to_zarr(temporary, mode="w-", encoding=encoding,
                                                                      consolidated=False, zarr_format=ZARR_FORMAT))
        else:
            # The netCDF image is made in memory and written with plain file I/O: a full disk or a file-size limit
            # is then an ordinary OSError, never a failure inside HDF5 (which can leave the library unusable).
            image = arrays.netcdf_image() if arrays is not None else netcdf_image(batch)
            _atomic_write(path, lambda temporary: Path(temporary).write_bytes(image))
        return path

    def read_batch(self, number: int, variables: list[str] | None = None) -> xr.Dataset:
        """One batch loaded in memory (optionally only some variables); an unreadable file raises
        :class:`CampaignDamagedError` naming it."""
        try:
            with _open_batch(self.batch_path(number)) as dataset:
                selected = dataset if variables is None else dataset[variables]
                return selected.load()
        except (OSError, KeyError, RuntimeError) as exc:
            raise self.damaged(number, f"cannot be read ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") from None

    def read_manifest(self) -> dict:
        path = self.root / MANIFEST_FILE
        if not path.is_file():
            raise FileNotFoundError(f"{self.root} is not a campaign directory (no {MANIFEST_FILE})")
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise CampaignDamagedError(f"{path} is damaged ({exc}); the campaign's record is lost: run the campaign "
                                       "again with --overwrite, or into another --out") from None

    def write_json(self, name: str, content: dict) -> None:
        self.write_text(name, json.dumps(content, indent=2, sort_keys=True, allow_nan=True) + "\n")

    def write_text(self, name: str, text: str) -> None:
        write_text_atomically(self.root / name, text)

    def scenario_name(self) -> str:
        """``scenario.name`` of the stored scenario."""
        import tomllib

        return tomllib.loads((self.root / SCENARIO_FILE).read_text(encoding="utf-8"))["scenario"]["name"]

    def missing_batches(self, plan: CampaignPlan) -> list[int]:
        done = set(self.completed_batches())
        return [number for number in range(plan.batch_count) if number not in done]


def open_store(root: Path, plan: CampaignPlan, scenario_toml: str, overwrite: bool = False) -> CampaignStore:
    """Create the campaign directory for ``plan``, or reopen it to resume; the returned store holds the
    writer lock until closed (use it as a context manager).

    A directory holding a campaign with a different identity is refused (:class:`CampaignMismatchError`)
    unless ``overwrite``, which deletes its campaign files (and nothing else). A non-empty directory
    that is not a campaign is always refused. Nothing is written before these checks pass.
    """
    if plan.storage == "zarr":
        import importlib.util

        if importlib.util.find_spec("zarr") is None:
            raise ValueError('campaign.format = "zarr" needs the zarr package: pip install "shiftmass[zarr]" (or use '
                             'campaign.format = "netcdf")')
    store = CampaignStore(root, plan.storage)
    resumable = check_directory(store.root, plan, overwrite)
    store.root.mkdir(parents=True, exist_ok=True)
    store.lock()
    try:
        store.remove_temporary_files()
        if not resumable:
            _remove_campaign_files(store)
            store.batch_dir.mkdir(exist_ok=True)
            store.write_text(SCENARIO_FILE, scenario_toml)
            store.write_json(MANIFEST_FILE, {"identity": plan.identity(), "versions": package_versions(),
                                             **git_state(), "started": _utc_now(), "completed": None,
                                             "batches": {}})
    except BaseException:
        store.close()
        raise
    return store


def check_directory(root: Path, plan: CampaignPlan, overwrite: bool = False) -> bool:
    """Whether ``root`` already holds the campaign of ``plan`` (resume); raises if it may not be used
    for it (see :func:`open_store`). Reads only."""
    store = CampaignStore(root)
    if not store.root.exists():
        return False
    if not store.root.is_dir():
        raise ValueError(f"campaign directory {store.root} exists and is not a directory")
    foreign = sorted(p.name for p in store.root.iterdir()
                     if p.name not in OWN_NAMES and not p.name.endswith(TEMP_SUFFIX))
    if foreign:
        raise ValueError(f"{store.root} is not a campaign directory (it holds {', '.join(foreign[:3])}); "
                         "choose an empty or new --out")
    manifest_path = store.root / MANIFEST_FILE
    if not manifest_path.is_file():
        return False
    stored = json.loads(manifest_path.read_text()).get("identity", {})
    if stored == plan.identity():
        return True
    if not overwrite:
        raise CampaignMismatchError(_mismatch_message(store.root, stored, plan.identity()))
    return False


def mark_completed(store: CampaignStore) -> None:
    """Record the completion time in the manifest."""
    manifest = store.read_manifest()
    manifest["completed"] = _utc_now()
    store.write_json(MANIFEST_FILE, manifest)


def load_batches(root: Path, lazy: bool = True, allow_partial: bool = False) -> xr.Dataset:
    """All completed batches concatenated along ``sample`` (sorted by sample index).

    ``lazy`` opens them as dask arrays (one chunk per batch: nothing is read until used, needs dask);
    otherwise they are read into memory. Missing batches raise unless ``allow_partial``.
    """
    import xarray as xr

    store = CampaignStore(root)
    manifest = store.read_manifest()
    identity = manifest["identity"]
    plan = CampaignPlan(identity["scenario_hash"], identity["seed"], identity["samples"], identity["batch_size"],
                        identity["stabilisation_threshold_rad"])
    missing = store.missing_batches(plan)
    if missing and not allow_partial:
        raise ValueError(f"campaign {store.root} is incomplete: {len(missing)} of {plan.batch_count} batches "
                         "missing (run the same command again to resume)")
    numbers = store.verified_batches()
    if not numbers:
        raise ValueError(f"campaign {store.root} holds no completed batch yet")
    if lazy:
        options = {"consolidated": False} if store.storage == "zarr" else {}
        results = xr.open_mfdataset([store.batch_path(n) for n in numbers], engine=_ENGINES[store.storage],
                                    combine="nested", concat_dim="sample", data_vars="minimal", coords="minimal",
                                    compat="override", join="exact", combine_attrs="override", **options)
    else:
        results = xr.concat([store.read_batch(n) for n in numbers], dim="sample", data_vars="minimal",
                            coords="minimal", compat="override", join="exact", combine_attrs="override")
    expected = np.concatenate([np.arange(*plan.batch_range(n)) for n in numbers])
    if not np.array_equal(results["sample"].values, expected):
        raise ValueError(f"campaign {store.root}: the batch files do not hold samples {expected[0]}…{expected[-1]} "
                         "in order (files from another campaign?)")
    return results


def package_versions() -> dict:
    """Installed versions of the packages that determine the results."""
    versions = {}
    for name in VERSIONED_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_state() -> dict:
    """``git_revision`` of the checkout holding this package ("unknown" outside one) and whether the
    package sources have uncommitted changes (``git_modified``, None when unknown)."""
    package = Path(__file__).resolve().parents[1]
    try:
        revision = subprocess.run(["git", "rev-parse", "HEAD"], cwd=package, capture_output=True, text=True,
                                  timeout=10, check=True).stdout.strip()
        changes = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=package, capture_output=True,
                                 text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return {"git_revision": "unknown", "git_modified": None}
    return {"git_revision": revision or "unknown", "git_modified": bool(changes)}


def _mismatch_message(root: Path, stored: dict, wanted: dict) -> str:
    differences = [f"{key}: stored {stored.get(key)!r}, requested {wanted[key]!r}"
                   for key in wanted if stored.get(key) != wanted[key]]
    return (f"{root} holds a different campaign ({'; '.join(differences)}); "
            "use --overwrite to replace it, or choose another --out")


def _remove_campaign_files(store: CampaignStore) -> None:
    if store.batch_dir.is_dir():
        for path in store.batch_dir.iterdir():
            if BATCH_PATTERN.match(path.name) or path.name.endswith(TEMP_SUFFIX):
                _remove(path)
    for name in (MANIFEST_FILE, SCENARIO_FILE):
        (store.root / name).unlink(missing_ok=True)
    store.remove_temporary_files()


def write_text_atomically(path: Path, text: str) -> None:
    """Replace ``path`` by ``text`` (UTF-8) atomically."""
    _atomic_write(Path(path), lambda temporary: Path(temporary).write_text(text, encoding="utf-8"))


def _atomic_write(path: Path, write) -> None:
    """Call ``write(temporary_path)`` (a new file beside ``path``), fsync it, rename it to ``path`` and fsync
    the folder."""
    temporary = path.parent / f"{path.name}.{secrets.token_hex(6)}{TEMP_SUFFIX}"
    try:
        os.close(os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))  # mode as umask allows
    except OSError as exc:
        raise _named(exc, path) from None
    try:
        write(temporary)
        _fsync(temporary)
        os.replace(temporary, path)
    except BaseException as exc:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise _named(exc, path) from None
        raise
    _fsync(path.parent)


def netcdf_image(data: xr.Dataset) -> bytes:
    """The netCDF-4 file of the NumPy-backed dataset ``data`` as bytes (:func:`netcdf_image_of` of its variables,
    coordinates included, and attributes)."""
    return netcdf_image_of({name: (variable.dims, variable.values, variable.attrs)
                            for name, variable in data.variables.items()}, dict(data.attrs))


WRITER_MODULES = ("h5py", "h5netcdf")
"""What :func:`netcdf_image_of` imports (≈ 40–50 ms in a fresh process)."""


def prefetch_writer() -> None:
    """Import the batch writer's libraries in a background thread, once per process, so that a process about to
    simulate does it while the compiled loop runs (the loop releases the GIL: ``kernels/closed_loop.py``) —
    the one-sample ``shiftmass run`` otherwise pays it after the loop. A failed import is left for the writer to
    report, where it is needed."""
    import sys
    import threading

    global _prefetch_started
    if _prefetch_started or all(name in sys.modules for name in WRITER_MODULES):
        return
    _prefetch_started = True

    def load() -> None:
        for name in WRITER_MODULES:
            try:
                __import__(name)
            except Exception:  # noqa: BLE001 - reported by the writer itself when it imports
                return

    threading.Thread(target=load, name="shiftmass-prefetch-writer", daemon=True).start()


_prefetch_started = False


def netcdf_image_of(variables: dict, attrs: dict | None = None) -> bytes:
    """The netCDF-4 file of ``variables`` ({name: (dims, values, attrs)}; a variable named as its one dimension
    is that dimension's coordinate) as bytes, written with h5netcdf's own API: numbers as they are, without a
    ``_FillValue`` (NaN is a value of a batch: a sample that ended), booleans as int8 with ``dtype = "bool"``
    and text as variable-length strings, as xarray encodes them — the same file as
    ``to_netcdf(engine="h5netcdf")`` (tests/test_storage.py) in half the time (xarray's writer looks up every
    dimension of every variable again: ≈ 10 ms a variable), and without importing xarray."""
    import io

    import h5netcdf
    import h5py

    sizes = {}
    for name, (dims, values, _) in variables.items():
        for dim, size in zip(dims, np.shape(values)):
            if sizes.setdefault(dim, size) != size:
                raise ValueError(f"variable {name!r}: dimension {dim!r} has size {size}, elsewhere {sizes[dim]}")
    buffer = io.BytesIO()
    with h5netcdf.File(buffer, "w") as file:
        file.dimensions = sizes
        for name, (dims, values, variable_attrs) in variables.items():
            values = np.asarray(values)
            extra = {}
            if values.dtype.kind == "b":
                values, extra = values.astype(np.int8), {"dtype": "bool"}
            if values.dtype.kind in "UO":  # text
                written = file.create_variable(name, tuple(dims), dtype=h5py.string_dtype(),
                                               data=values.astype(object))
            elif values.dtype.kind in "iuf":
                written = file.create_variable(name, tuple(dims), data=values)
            else:
                raise TypeError(f"variable {name!r}: cannot store dtype {values.dtype} in a batch")
            for key, value in {**variable_attrs, **extra}.items():
                written.attrs[key] = value
        for key, value in (attrs or {}).items():
            file.attrs[key] = value
    return buffer.getvalue()


@contextmanager
def without_dask_probes():
    """Build and write in-memory (NumPy-backed) xarray objects without xarray importing Dask to find out.

    xarray asks, for new variables, whether their data are Dask arrays (importing ``dask.array``, ≈ 0.3 s)
    and, for every netCDF write, which Dask scheduler is active (importing ``distributed``, ≈ 0.2 s). While
    ``dask.array`` is not imported no object can be a Dask array, and while ``distributed`` is not imported no
    cluster can be active (a local Dask scheduler only changes the lock of a write, and a write from memory
    needs a plain thread lock). Inside this context xarray gets exactly those answers; outside it (or once the
    modules are imported) everything is as before, so a later lazy ``load_campaign`` still sees its Dask
    arrays. Only the private hooks below are touched; with another xarray layout the context does nothing."""
    import sys

    try:
        from xarray.backends import locks, writers
        from xarray.namedarray import pycompat
    except ImportError:
        yield
        return
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    fill_cache = isinstance(cache, dict) and "dask" not in cache and "dask.array" not in sys.modules
    hooks = [module for module in (locks, writers) if hasattr(module, "get_dask_scheduler")]
    saved = [(module, module.get_dask_scheduler) for module in hooks] if "distributed" not in sys.modules else []
    if fill_cache:
        cache["dask"] = _NO_DASK
    for module, _ in saved:
        module.get_dask_scheduler = _no_dask_scheduler
    try:
        yield
    finally:
        if fill_cache and cache.get("dask") is _NO_DASK:
            del cache["dask"]
        for module, function in saved:
            module.get_dask_scheduler = function


def _no_dask_scheduler(get=None, collection=None):
    """xarray's answer when no Dask scheduler is active."""
    return None


class _NoDask:
    """xarray's record of an unavailable duck-array module (``pycompat.DuckArrayModule`` when the import fails)."""

    module = None
    type = ()
    available = False

    @property
    def version(self):
        from packaging.version import Version

        return Version("0.0.0")


_NO_DASK = _NoDask()


def _named(exc: OSError, path: Path) -> OSError:
    """``exc`` as an OSError naming ``path`` (libraries such as h5py report the error number but no file, or
    name the temporary file), with the system's short description of the error. The half-written file
    objects of the failed write are released here, quietly: their clean-up fails again (the disk is still
    full) and h5py would print that as "Exception ignored" tracebacks."""
    import gc
    import sys

    exc.__traceback__ = None
    hook, sys.unraisablehook = sys.unraisablehook, lambda unraisable: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    code = exc.errno
    if code is None:
        import re

        found = re.search(r"errno\s*=\s*(\d+)", str(exc))
        code = int(found.group(1)) if found else None
    if code is None:
        return OSError(f"cannot write {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}")
    return OSError(code, os.strerror(code), str(path))


def _atomic_write_folder(path: Path, write) -> None:
    """Call ``write(temporary_folder)`` beside ``path``, fsync what it wrote, and rename it to ``path`` (a store
    already at ``path`` — a recomputed batch — is moved aside first, then deleted)."""
    temporary = path.parent / f"{path.name}.{secrets.token_hex(6)}{TEMP_SUFFIX}"
    try:
        write(temporary)
        for folder, _, names in os.walk(temporary):
            for name in names:
                _fsync(os.path.join(folder, name))
        previous = None
        if path.exists():
            previous = path.parent / f"{path.name}.{secrets.token_hex(6)}.old{TEMP_SUFFIX}"
            os.replace(path, previous)
        os.replace(temporary, path)
        if previous is not None:
            shutil.rmtree(previous, ignore_errors=True)
    except BaseException as exc:
        shutil.rmtree(temporary, ignore_errors=True)
        if isinstance(exc, OSError):
            raise _named(exc, path) from None
        raise
    _fsync(path.parent)


def _fsync(path) -> None:
    """Flush a file's (or a folder's entries') data to disk."""
    descriptor = os.open(path, os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


_ENGINES = {"netcdf": "h5netcdf", "zarr": "zarr"}


def _open_batch(path: Path) -> xr.Dataset:
    import xarray as xr

    engine = "zarr" if path.suffix == ".zarr" else "h5netcdf"
    return xr.open_dataset(path, engine=engine, **({"consolidated": False} if engine == "zarr" else {}))


def _remove(path: Path) -> None:
    """Delete a file or a folder (a Zarr store)."""
    if path.is_dir():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _utc_now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def json_ready(value):
    """``value`` with numpy scalars and arrays turned into JSON types (NaN → None)."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [json_ready(v) for v in value]
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (float, np.floating)):
        return None if not np.isfinite(value) else float(value)
    return value
