"""``shiftmass reproduce``: run every analysis behind the paper's figures, then write a report that maps each
claim of the paper to our numbers and a verdict.

Layout of the output folder (everything linked relatively, so the folder can be zipped and mailed)::

    OUT/report.html, OUT/report.md     the report
    OUT/figures/<name>.png, .nc        each figure next to the data it plots
    OUT/logs/<part>.log                the traceback of a part that failed
    OUT/reproduction.json              what ran, wall times, versions, verdict counts

Parts run on a pool of ``workers`` processes (default: the cores) so the reproduction uses the machine: the
long studies (Figs. 5, 6, 7 and the size study) as one task per altitude, the others as one task each; the
results do not depend on the worker count (each computation is a pure function of its settings). A part
that fails is reported as failed with the first line of its error; the other parts go on.
"""

from __future__ import annotations

import inspect
import json
import os
import platform
import subprocess
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path

from shiftmass import __version__
from shiftmass.reports.claims import VERDICTS, Claim, assess

PARTS: tuple[str, ...] = ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "size", "savings")
"""Figure analyses of the registry run by a reproduction, in report order: the paper's figures, then the new
studies (vehicle size, actuator savings)."""
PAPER_PARTS: tuple[str, ...] = PARTS[:8]
"""The analyses behind the paper's own figures (``--parts paper``)."""
PROFILES = ("paper", "realistic")
VERSION_PACKAGES = ("numpy", "scipy", "numba", "pymsis", "ppigrf", "pyerfa", "xarray", "h5netcdf", "matplotlib",
                    "control")
SUMMARY_FILE = "reproduction.json"


@dataclass
class PartResult:
    """One analysis of the reproduction: what it wrote, how long it took, how it ended."""

    name: str
    status: str  # "ok" | "failed" | "skipped"
    seconds: float = 0.0
    files: list[str] = field(default_factory=list)
    error: str = ""
    captions: dict[str, str] = field(default_factory=dict)


def _accepts(function, name: str) -> bool:
    try:
        return name in inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False


def run_part(name: str, figures: str, quick: bool, profile: str, logs: str) -> PartResult:
    """Run one registered analysis into ``figures`` (in a worker process); never raises."""
    import importlib

    from shiftmass.analyses.registry import FIGURES

    start = time.perf_counter()
    try:
        module = importlib.import_module(FIGURES[name])
        options = {"quick": quick}
        if _accepts(module.run, "profile"):
            options["profile"] = profile
        paths = module.run(Path(figures), **options)
    except Exception as exc:  # a failed part is reported, the others go on
        Path(logs).mkdir(parents=True, exist_ok=True)
        (Path(logs) / f"{name}.log").write_text(traceback.format_exc())
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return PartResult(name, "failed", time.perf_counter() - start, error=f"{type(exc).__name__}: {first}")
    return PartResult(name, "ok", time.perf_counter() - start, files=[Path(p).name for p in paths],
                      captions=_captions(paths))


def _captions(paths) -> dict[str, str]:
    import xarray as xr

    captions = {}
    for path in paths:
        path = Path(path)
        if path.suffix == ".nc":
            with xr.open_dataset(path, engine="h5netcdf") as data:
                captions[path.stem] = str(data.attrs.get("caption", ""))
    return captions


def git_revision() -> str:
    """The git revision of the package's checkout (with ``-dirty`` when it has uncommitted changes), or
    ``unknown`` for an installed package."""
    folder = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(folder), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(folder), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown (not a git checkout)"
    return head + ("-dirty" if dirty else "")


def software_versions() -> dict[str, str]:
    from importlib import metadata

    versions = {"python": platform.python_version(), "shiftmass": __version__}
    for name in VERSION_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


@dataclass
class Reproduction:
    """Everything the report shows."""

    quick: bool
    profile: str
    workers: int
    parts: list[PartResult]
    claims: list[Claim]
    seconds: float
    revision: str
    versions: dict[str, str]
    command: str

    def verdict_counts(self) -> dict[str, int]:
        return {v: sum(c.verdict == v for c in self.claims) for v in VERDICTS}


def reproduce(out: Path, quick: bool = False, profile: str = "realistic", workers: int | None = None,
              parts: tuple[str, ...] = PARTS, progress=None, command: str = "shiftmass reproduce") -> Reproduction:
    """Run ``parts`` into ``out/figures`` and write ``out/report.md``, ``out/report.html`` and
    ``out/reproduction.json``; return what was run. ``progress(done, total, name)`` is called as parts end."""
    from shiftmass.reports.render import write_reports

    if profile not in PROFILES:
        raise ValueError(f"--profile {profile!r} unknown; choose one of {list(PROFILES)}")
    out = Path(out)
    figures, logs = out / "figures", out / "logs"
    figures.mkdir(parents=True, exist_ok=True)
    workers = max(1, min(len(parts), workers or os.cpu_count() or 1))
    start = time.perf_counter()
    results: dict[str, PartResult] = {}
    # the longest parts first, so the pool ends together
    order = sorted(parts, key=lambda name: -_EXPECTED_SECONDS.get(name, 1.0))
    with _joint_sweeps(parts, quick):
        if workers == 1:
            for name in order:
                results[name] = run_part(name, str(figures), quick, profile, str(logs))
                if progress:
                    progress(len(results), len(parts), name)
        else:
            for name, result in _run_parallel(order, workers, str(figures), quick, profile, str(logs)):
                results[name] = result
                if progress:
                    progress(len(results), len(parts), name)
    ordered = [results[name] for name in parts]
    claims = [claim for part in ordered for claim in
              (assess(part.name, figures) if part.status == "ok" else
               [Claim(part.name, "(the part's claims)", part.error, "failed", "the part did not run to the end; "
                                                                              f"traceback in logs/{part.name}.log")])]
    reproduction = Reproduction(quick, profile, workers, ordered, claims, time.perf_counter() - start,
                                git_revision(), software_versions(), command)
    write_reports(out, reproduction)
    summary = {"quick": quick, "profile": profile, "workers": workers, "seconds": reproduction.seconds,
               "revision": reproduction.revision, "versions": reproduction.versions,
               "verdicts": reproduction.verdict_counts(), "parts": [asdict(p) for p in ordered],
               "claims": [asdict(c) for c in claims]}
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=2, ensure_ascii=False))
    return reproduction


JOINT_SWEEP_PARTS = ("fig5", "fig6")
"""Parts whose sweeps (``pid_study.sweep``: the same orbits, samples and draws) run as one computation when more
than one of them is asked for (``pid_study.joint_sweeps``): a sample's track and pieces serve every design
point, and the point the figures share (m/M = 3 %, d_p = 3 % R) runs once."""


@contextmanager
def _joint_sweeps(parts, quick: bool):
    import importlib

    from shiftmass.analyses.pid_study import joint_sweeps
    from shiftmass.analyses.registry import FIGURES

    joint = [name for name in JOINT_SWEEP_PARTS if name in parts]
    if len(joint) < 2:
        yield
        return
    with joint_sweeps(*(importlib.import_module(FIGURES[name]).sweep_spec(quick) for name in joint)):
        yield


SPLIT_PARTS = ("fig7", "fig5", "fig6", "size", "savings")
"""Analyses whose independent per-altitude computations (``analyses.common.map_altitudes``) run as separate
tasks of the shared worker pool: each of these runs in a thread of this process, the others as whole tasks."""
QUEUE_WAIT_S = 60.0


def _run_parallel(order: list[str], workers: int, figures: str, quick: bool, profile: str, logs: str):
    """Yield ``(name, PartResult)`` as the parts end. One pool of ``workers`` processes (forked from the
    campaign forkserver) serves everything: the per-altitude tasks of :data:`SPLIT_PARTS` (queued first, the
    longest parts first, so the pool ends together) and then the other parts, each one task. The results do
    not depend on where a task ran."""
    import multiprocessing
    import sys
    import threading
    from concurrent.futures import ThreadPoolExecutor

    from shiftmass.analyses.common import altitudes_mapped_by
    from shiftmass.simulation.executors import start_forkserver

    split = [name for name in order if name in SPLIT_PARTS]
    whole = [name for name in order if name not in SPLIT_PARTS]
    method = "forkserver" if sys.platform.startswith("linux") else "spawn"
    if method == "forkserver":
        start_forkserver()
    queued = {name: threading.Event() for name in split}
    part = threading.local()

    def run_split(name: str) -> PartResult:
        part.name = name
        try:
            return run_part(name, figures, quick, profile, logs)
        finally:
            queued[name].set()

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method)) as pool:
        def mapper(function, items):
            name = getattr(part, "name", None)
            if name in queued:  # queue behind the split parts listed before this one (longest first)
                for before in split[:split.index(name)]:
                    queued[before].wait(QUEUE_WAIT_S)
            futures = [pool.submit(function, item) for item in items]
            if name in queued:
                queued[name].set()
            return (future.result() for future in futures)

        with altitudes_mapped_by(mapper), ThreadPoolExecutor(max_workers=max(1, len(split))) as threads:
            futures = {threads.submit(run_split, name): name for name in split}
            for name in split:  # the split parts' tasks first in the queue
                queued[name].wait(QUEUE_WAIT_S)
            futures.update({pool.submit(run_part, name, figures, quick, profile, logs): name for name in whole})
            for future in as_completed(futures):
                name = futures[future]
                try:
                    yield name, future.result()
                except Exception as exc:  # the worker itself died
                    yield name, PartResult(name, "failed", error=f"worker process ended: {exc!r}")


_EXPECTED_SECONDS = {"savings": 300.0, "fig7": 40.0, "fig5": 30.0, "fig6": 30.0, "size": 15.0, "fig9": 8.0, "fig4": 6.0, "fig3": 6.0,
                     "fig2": 4.0, "fig8": 1.0}
"""Rough wall time of each part at the paper's counts (s), only used to start the longest first."""
