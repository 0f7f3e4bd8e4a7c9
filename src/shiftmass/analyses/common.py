"""Conditions shared by the paper's figure analyses, and how their data are written.

The paper states a 10:30 LTAN circular sun-synchronous orbit in moderate solar activity but no epoch;
we use the June solstice 2024 (also the season of its Fig. 3a).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import xarray as xr

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
LTAN_H = 10.5
ACTIVITY = "moderate"
ALTITUDES_KM = (250.0, 300.0, 350.0, 400.0, 450.0)
NETCDF_ENGINE = "h5netcdf"
"""netCDF-4 (HDF5) through h5netcdf/h5py."""


def orbit_track_coordinates(phase: np.ndarray) -> dict:
    """Coordinates of the along-orbit figures: the circular-orbit altitudes (km) × orbit phase (orbits)."""
    return {
        "altitude": ("altitude", np.array(ALTITUDES_KM), {"units": "km", "long_name": "circular-orbit altitude a - R_E"}),
        "orbit_phase": ("orbit_phase", phase, {"units": "orbits",
                                               "long_name": "time since the ascending node / nodal period"}),
    }


CAPTION_ATTR = "caption"
"""Dataset attribute holding a figure's caption block: what was run, samples × orbits, dispersions, models,
the choices the paper leaves open. ``write_figure`` prints it under the plot."""
CAPTION_FONT_SIZE = 7.5
CAPTION_LINE_PX = 20.0  # 7.5 pt × 1.25 line spacing at 150 dpi


_MAPPERS: list[Callable] = []  # innermost last; empty: the built-in map (in this process, in order)
_WRITING = threading.Lock()  # analyses run in threads by ``shiftmass reproduce`` write their figures one at a time


def map_altitudes(function: Callable, altitudes) -> list:
    """``[function(a) for a in altitudes]``: the independent per-altitude computations of an analysis (pure
    functions of their argument, picklable), run by the mapper of :func:`altitudes_mapped_by` when one is set
    (``shiftmass reproduce``: a process pool shared by every analysis), else here in order. The results are
    the same bits either way."""
    return list(iter_altitudes(function, altitudes))


def iter_altitudes(function: Callable, altitudes):
    """:func:`map_altitudes` yielding each result, in order, as soon as it is there (for a progress bar)."""
    mapper = _MAPPERS[-1] if _MAPPERS else map
    yield from mapper(function, list(altitudes))


@contextmanager
def altitudes_mapped_by(mapper: Callable):
    """Within the block, :func:`map_altitudes` runs through ``mapper(function, items)`` (e.g. a pool's map)."""
    _MAPPERS.append(mapper)
    try:
        yield
    finally:
        _MAPPERS.remove(mapper)


def write_figure(out_dir: Path, name: str, data: xr.Dataset, plot: Callable[[xr.Dataset, Path], None]) -> list[Path]:
    """Write ``name.nc`` (the data) and ``name.png`` (``plot(data, path)``) into ``out_dir``; return both.
    The dataset's ``caption`` attribute, when present, is printed as a caption block under the plot."""
    out_dir = Path(out_dir)
    netcdf, png = out_dir / f"{name}.nc", out_dir / f"{name}.png"
    with _WRITING:  # matplotlib and the netCDF library are not made for concurrent use from threads
        write_dataset(data, netcdf)
        plot(data, png)
        caption = data.attrs.get(CAPTION_ATTR)
        if caption:
            add_caption_block(png, str(caption))
    return [png, netcdf]


def plural(count: float, noun: str) -> str:
    """``"1 orbit"``, ``"4 orbits"``, ``"0.5 orbits"``, ``"1 sample"``, ``"100 samples"``."""
    return f"{count:g} {noun}" if float(count) == 1.0 else f"{count:g} {noun}s"


def wrap_caption(text: str, width: int) -> list[str]:
    """The caption's paragraphs (separated by newlines) wrapped to ``width`` characters."""
    import textwrap

    lines: list[str] = []
    for paragraph in text.split("\n"):
        lines.extend(textwrap.wrap(paragraph, width=width, subsequent_indent="  ") or [""])
    return lines


def add_caption_block(png: Path, caption: str) -> None:
    """Append ``caption`` as a text block under the image in ``png`` (pixels of the plot unchanged)."""
    import matplotlib.image as mpimg
    from matplotlib.figure import Figure

    image = mpimg.imread(png)
    height, width = image.shape[:2]
    dpi = 150.0
    lines = wrap_caption(caption, width=max(60, int(width / 9.0)))
    block = int(CAPTION_LINE_PX * (len(lines) + 1))
    figure = Figure(figsize=(width / dpi, (height + block) / dpi), dpi=dpi)
    figure.figimage(image, xo=0, yo=block, origin="upper")
    figure.text(8.0 / width, (block - 6.0) / (height + block), "\n".join(lines), fontsize=CAPTION_FONT_SIZE,
                va="top", ha="left", family="DejaVu Sans", linespacing=1.25)
    figure.savefig(png, dpi=dpi)


def sample_statistics(values: np.ndarray, failed: np.ndarray | None = None,
                      moments: dict | None = None) -> dict[str, float]:
    """Monte Carlo statistics of all entries of ``values`` (1-D); failed (``failed`` or non-finite) samples
    count as exceeding every value (+∞), never dropped: n_total, n_failed, the paper's 3σ value (mean + 3
    std, ddof = 1) with its 95 % seeded-bootstrap interval (+∞ when a sample failed), the median and 99 %
    order-statistic quantile with its distribution-free 95 % interval, and the Wilks 99 %/95 % tolerance
    bound (NaN below the 299 samples it needs). ``moments``: the ``column_statistics`` of these values computed
    already (:func:`cell_statistics`)."""
    from shiftmass.simulation.statistics import (COVERAGE, STATISTICS, column_statistics, empirical_quantile,
                                                 exceeding_values, quantile_interval, tolerance_bound)

    values = exceeding_values(values, failed)
    n_failed = int(np.isinf(values).sum())
    result = {"n_total": values.size, "n_failed": n_failed, "median": empirical_quantile(values, 0.5),
              "quantile_99": empirical_quantile(values, COVERAGE),
              "tolerance_99_95": tolerance_bound(values, COVERAGE).value}
    result["quantile_99_ci_low"], result["quantile_99_ci_high"] = quantile_interval(values, COVERAGE)
    if n_failed:
        moments = dict.fromkeys(STATISTICS, np.inf)
    elif moments is None:
        moments = dict(zip(STATISTICS, column_statistics(values[:, None])[:, 0]))
    for name in ("mean", "std", "three_sigma", "three_sigma_ci_low", "three_sigma_ci_high"):
        result[name] = float(moments[name])
    return result


def cell_statistics(values: np.ndarray, failed: np.ndarray) -> list[dict[str, float]]:
    """:func:`sample_statistics` of every row of ``values`` (cells × samples; ``failed`` the same shape), with the
    bootstrap of all cells that have no failed sample in one pass: each cell gets the resamples it gets alone
    (one seed, the same drawn indices for every column), at the cost of one cell."""
    from shiftmass.simulation.statistics import STATISTICS, column_statistics, exceeding_values

    values, failed = np.atleast_2d(values), np.atleast_2d(failed)
    clean = np.array([np.all(np.isfinite(exceeding_values(row, flags))) for row, flags in zip(values, failed)],
                     dtype=bool)
    moments = column_statistics(np.asarray(values[clean], dtype=float).T) if clean.any() else None
    results, column = [], 0
    for row, flags, whole in zip(values, failed, clean):
        result = sample_statistics(row, flags, moments=dict(zip(STATISTICS, moments[:, column])) if whole else None)
        column += int(whole)
        results.append(result)
    return results


def write_dataset(data: xr.Dataset, path: Path) -> Path:
    """Write ``data`` as netCDF-4 to ``path`` (parents created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data.to_netcdf(path, engine=NETCDF_ENGINE)
    return path
