"""Monte Carlo campaigns and design-point sweeps: run, resume, load and summarise.

A campaign runs ``scenario.campaign.samples`` samples of one scenario in batches of
``scenario.campaign.batch_size``; each batch is computed by :func:`simulate_batch` on an executor
(:mod:`shiftmass.simulation.executors`) and written as soon as it completes
(:mod:`shiftmass.simulation.storage`). Sample i depends only on (scenario, i), so the stored results are
the same bits whatever the executor, the worker count, the completion order or how often the campaign
was interrupted and resumed. Memory grows with the batch size and the output points, never with the
number of samples.

A sweep runs one campaign per design point of a grid over scenario keys, in sub-directories named from
the overrides, with ``sweep.json`` listing them. Every design point keeps the campaign seed, so sample i
sees the same dispersions at every point (common random numbers).
"""

from __future__ import annotations

import json
import re
import sys
from contextlib import contextmanager
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

from shiftmass.simulation.batches import (DRAW_PREFIX, PER_SAMPLE_ATTRS, batch_arrays, simulate_batch,
                                          simulate_batch_to_file)
from shiftmass.simulation.executors import make_executor
from shiftmass.simulation.metrics import DEFAULT_STABILISATION_THRESHOLD, METRIC_UNITS
from shiftmass.simulation.storage import (CampaignMismatchError, CampaignPlan, CampaignStore, batch_checksum,
                                          check_directory, json_ready, load_batches, mark_completed, open_store,
                                          write_text_atomically)

if TYPE_CHECKING:  # a campaign run never imports xarray here: its workers write plain arrays (batches.py)
    import xarray as xr

SWEEP_FILE = "sweep.json"
SWEEP_FORMAT_VERSION = 1
SUMMARY_VARIABLES = [*METRIC_UNITS, "failed", "reason"]
_UNSAFE_NAME_CHARACTERS = re.compile(r"[^A-Za-z0-9._=+-]+")


def assemble_batch(samples: list[xr.Dataset], indices: np.ndarray,
                   stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> xr.Dataset:
    """Stack sample datasets along a new ``sample`` dimension (coordinate ``indices``), turn their
    per-sample attributes into variables over ``sample`` (status, reason, failure time, and the ``draw_*``
    dispersion draws: scalars, or vectors with a ``<name>_component`` dimension) and add the per-sample
    metrics of :func:`shiftmass.simulation.statistics.sample_metrics`."""
    first = samples[0]
    for sample in samples[1:]:
        if not np.array_equal(sample["time"].values, first["time"].values):
            raise ValueError("samples of one scenario must share the output times")
    trajectories = {name: (("sample",) + first[name].dims, np.stack([s[name].values for s in samples]),
                           first[name].attrs) for name in first.data_vars}
    per_sample = {name: [s.attrs[name] for s in samples] for name in PER_SAMPLE_ATTRS}
    draws = {name: [s.attrs[name] for s in samples] for name in first.attrs if name.startswith(DRAW_PREFIX)}
    coords = {name: (first[name].values, first[name].attrs) for name in first.coords}
    return batch_arrays(trajectories, per_sample, draws, indices, coords, stabilisation_threshold).to_dataset()


def campaign_plan(scenario, stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> CampaignPlan:
    """What identifies the results of ``scenario``'s campaign (see :class:`storage.CampaignPlan`)."""
    from shiftmass.simulation.scenario import scenario_hash

    settings = scenario.campaign
    return CampaignPlan(scenario_hash(scenario), settings.seed, settings.samples, settings.batch_size,
                        float(stabilisation_threshold), settings.format)


class _ExecutorHandle:
    """An executor given by the caller (left open), or one named by kind, started on first use and
    closed with the handle."""

    def __init__(self, executor, workers: int | None, scheduler: str | None, quiet: bool) -> None:
        self._given = None if isinstance(executor, str) else executor
        self._kind, self._settings = executor, (workers, scheduler, quiet)
        if self._given is None:
            make_executor(executor, workers, scheduler, quiet=quiet, check_only=True)
        self._started = None

    def get(self):
        if self._given is not None:
            return self._given
        if self._started is None:
            self._started = make_executor(self._kind, *self._settings)
        return self._started

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        if self._started is not None:
            self._started.close()


def run_campaign(scenario, out_dir: Path, executor="processes", samples: int | None = None, progress: bool = True,
                 overwrite: bool = False, workers: int | None = None, scheduler: str | None = None,
                 stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> Path:
    """Run (or resume) the campaign of ``scenario`` in ``out_dir``; returns the directory.

    ``samples`` overrides ``campaign.samples`` (the stored scenario records the value used). Only the
    batches missing from ``out_dir`` are computed. ``executor`` is an executor object (left open) or
    the name of one (``"serial"``, ``"processes"``: all cores unless ``workers``, ``"dask"``: a local
    cluster of ``workers`` processes or the cluster at ``scheduler``), started only if something is
    missing and closed at the end. ``progress`` shows a progress bar on stderr (and Dask warnings).
    A directory holding another campaign raises :class:`CampaignMismatchError` unless ``overwrite``.
    """
    if samples is not None:
        from shiftmass.simulation.scenario import with_overrides

        scenario = with_overrides(scenario, {"campaign.samples": samples})
    plan = campaign_plan(scenario, stabilisation_threshold)
    with _ExecutorHandle(executor, workers, scheduler, quiet=not progress) as handle:
        return _run_plan(scenario, plan, Path(out_dir), handle, progress, overwrite)


def _run_plan(scenario, plan: CampaignPlan, out_dir: Path, executor: _ExecutorHandle, progress: bool,
              overwrite: bool) -> Path:
    with open_store(out_dir, plan, scenario.to_toml(), overwrite) as store:
        repaired = store.repair(plan)
        if repaired and progress:
            print(f"{store.root}: recomputing {len(repaired)} batch(es): " + "; ".join(repaired), file=sys.stderr)
        missing = store.missing_batches(plan)
        if missing:
            ranges = [plan.batch_range(number) for number in missing]
            done = plan.samples - sum(stop - start for start, stop in ranges)
            with _progress_bar(progress, plan.samples, done, store.root.name) as advance:
                runner = executor.get()
                if runner.local_files:  # workers write their batches: nothing heavy passes through here
                    root = str(store.root.resolve())
                    tasks = [(scenario, start, stop, plan.stabilisation_threshold, root, number)
                             for (start, stop), number in zip(ranges, missing)]
                    for position, (count, checksum) in runner.imap_unordered(simulate_batch_to_file, tasks):
                        store.record_batch(missing[position], checksum)
                        advance(count)
                else:
                    tasks = [(scenario, start, stop, plan.stabilisation_threshold) for start, stop in ranges]
                    for position, batch in runner.imap_unordered(simulate_batch, tasks):
                        path = store.write_batch(missing[position], batch)
                        store.record_batch(missing[position], batch_checksum(path))
                        advance(batch.sizes["sample"])
        if missing or store.read_manifest().get("completed") is None:
            mark_completed(store)
        return store.root


def load_campaign(out_dir: Path, lazy: bool = True, allow_partial: bool = False) -> xr.Dataset:
    """The campaign's results: every batch concatenated along ``sample`` (coordinate 0 … n − 1).

    ``lazy`` (default) returns dask-backed arrays, one chunk per batch, so nothing is read until used;
    ``lazy=False`` reads everything into memory. An incomplete campaign raises unless ``allow_partial``.
    """
    return load_batches(Path(out_dir), lazy=lazy, allow_partial=allow_partial)


def summarize(out_dir: Path) -> xr.Dataset:
    """Campaign summary (:func:`shiftmass.simulation.statistics.summarize_metrics`) of ``out_dir``.

    Reads only the per-sample metrics, batch by batch. Works on an incomplete campaign (the completed
    batches; attrs ``batches_done`` / ``batches``) so progress can be inspected while it runs.
    """
    store = CampaignStore(Path(out_dir))
    manifest = store.read_manifest()
    numbers = store.verified_batches()
    if not numbers:
        raise ValueError(f"campaign {store.root} holds no completed batch yet")
    import xarray as xr

    from shiftmass.simulation.statistics import summarize_metrics

    metrics = xr.concat([store.read_batch(n, SUMMARY_VARIABLES) for n in numbers], dim="sample")
    summary = summarize_metrics(metrics, **_summary_bounds(store))
    identity = manifest["identity"]
    batches = -(-identity["samples"] // identity["batch_size"])
    summary.attrs.update({
        "campaign": str(store.root), "scenario": store.scenario_name(),
        "scenario_hash": identity["scenario_hash"], "seed": identity["seed"],
        "planned_samples": identity["samples"], "batches_done": len(numbers), "batches": batches,
        "stabilisation_threshold_rad": identity["stabilisation_threshold_rad"],
    })
    return summary


def _summary_bounds(store: CampaignStore) -> dict:
    """The stored scenario's run length (s; where unsettled samples are censored, used when the batches
    predate the ``run_length_s`` attribute) and travel limits ({mass: largest |travel|, m})."""
    from shiftmass.simulation.scenario import load_scenario
    from shiftmass.simulation.storage import SCENARIO_FILE

    scenario = load_scenario(store.root / SCENARIO_FILE)
    limits = {mass.name: max(abs(mass.s_min), abs(mass.s_max)) for mass in scenario.masses}
    return {"travel_limits": limits, "default_run_length": scenario.orbit.duration}


def design_point_name(position: int, overrides: dict) -> str:
    """Directory name of a design point: its position and the overrides, e.g.
    ``003_controller.bandwidth_factor=2.5``; characters unsafe in file names become ``-``."""
    parts = [f"{key}={_value_text(value)}" for key, value in overrides.items()]
    return _UNSAFE_NAME_CHARACTERS.sub("-", f"{position:03d}_" + "_".join(parts))


def run_sweep(scenario, grid: dict[str, list], out_dir: Path, executor="processes", samples: int | None = None,
              progress: bool = True, overwrite: bool = False, workers: int | None = None,
              scheduler: str | None = None,
              stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> Path:
    """Run (or resume) one campaign per design point of ``grid`` ({key: [values]}) in sub-directories of
    ``out_dir``, listed in ``sweep.json``; returns ``out_dir``. All design points share the campaign
    settings (seed, samples, batch size): common random numbers. One executor (as in
    :func:`run_campaign`) serves every point. Every point is checked before anything is written."""
    from shiftmass.simulation.scenario import scenario_hash, sweep_grid, with_overrides

    shared = sorted(key for key in grid if key.split(".")[0] == "campaign")
    if shared:
        raise ValueError(f"sweep keys {', '.join(shared)}: campaign settings are shared by every design point "
                         "(common random numbers); set them in the scenario or with --samples")
    if samples is not None:
        scenario = with_overrides(scenario, {"campaign.samples": samples})
    points = sweep_grid(scenario, grid)
    entries = [{"directory": design_point_name(i, overrides), "overrides": json_ready(overrides),
                "scenario_hash": scenario_hash(point)} for i, (overrides, point) in enumerate(points)]
    plans = [campaign_plan(point, stabilisation_threshold) for _, point in points]
    root = Path(out_dir)
    record = {"format": SWEEP_FORMAT_VERSION, "base_scenario_hash": scenario_hash(scenario),
              "grid": json_ready(grid), "points": entries}
    _check_sweep_directory(root, record, overwrite)
    for entry, plan in zip(entries, plans):
        check_directory(root / entry["directory"], plan, overwrite)
    with _ExecutorHandle(executor, workers, scheduler, quiet=not progress) as handle:
        root.mkdir(parents=True, exist_ok=True)
        write_text_atomically(root / SWEEP_FILE, json.dumps(record, indent=2, sort_keys=True) + "\n")
        for entry, (_, point), plan in zip(entries, points, plans):
            _run_plan(point, plan, root / entry["directory"], handle, progress, overwrite)
    return root


def summarize_sweep(out_dir: Path) -> list[tuple[dict, xr.Dataset]]:
    """``(design point entry of sweep.json, summary)`` for each design point of the sweep in ``out_dir``."""
    record = read_sweep(out_dir)
    return [(entry, summarize(Path(out_dir) / entry["directory"])) for entry in record["points"]]


def read_sweep(out_dir: Path) -> dict:
    """Contents of ``sweep.json`` (FileNotFoundError if ``out_dir`` is not a sweep)."""
    path = Path(out_dir) / SWEEP_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{out_dir} is not a sweep directory (no {SWEEP_FILE})")
    return json.loads(path.read_text())


def _check_sweep_directory(root: Path, record: dict, overwrite: bool) -> None:
    path = root / SWEEP_FILE
    if path.is_file():
        stored = json.loads(path.read_text())
        if stored != record and not overwrite:
            raise CampaignMismatchError(f"{root} holds a different sweep (stored grid {stored.get('grid')!r}, "
                                        f"requested {record['grid']!r}, or another base scenario); use --overwrite "
                                        "to replace it, or choose another --out")
    elif root.is_dir() and any(root.iterdir()):
        raise ValueError(f"{root} is not a sweep directory and not empty; choose an empty or new --out")


def _value_text(value) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ",".join(_value_text(v) for v in value)
    return str(value)


def _rate_column():
    """A rich column with the samples per second (rich's estimate over the recent batches)."""
    from rich.progress import ProgressColumn
    from rich.text import Text

    class RateColumn(ProgressColumn):
        def render(self, task) -> Text:
            speed = task.finished_speed or task.speed
            return Text(f"{speed:.1f}/s" if speed else "–/s", style="progress.data.speed")

    return RateColumn()


@contextmanager
def _progress_bar(enabled: bool, total: int, done: int, label: str):
    """Yields ``advance(samples)``: a rich bar on stderr (samples done, rate, elapsed, ETA), updated per
    completed batch, or a no-op when disabled (rich is then not imported)."""
    if not enabled:
        yield lambda samples: None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("samples"),
                        _rate_column(), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                        console=Console(stderr=True))
    with progress:
        task = progress.add_task(label, total=total, completed=done)
        yield lambda samples: progress.advance(task, samples)
