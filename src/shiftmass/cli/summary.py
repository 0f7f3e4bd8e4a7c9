"""``shiftmass summary DIR [--json]``: statistics of a campaign (or of every design point of a sweep).

The table shows angles in degrees and travel in millimetres; ``--json`` gives the same numbers in SI
units (rad, m, N·m·s, s), NaN as null.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

DISPLAY_UNITS = {"rad": ("deg", math.degrees(1.0)), "m": ("mm", 1e3)}
STATISTIC_COLUMNS = ("n", "mean", "std", "3σ", "q99.73%")
INTERVAL_COLUMNS = ("mean", "3σ")
TABLE_WIDTH = 100  # characters, when the output is not a terminal


def register(subparsers) -> None:
    parser = subparsers.add_parser("summary", help="statistics of a campaign or sweep directory")
    parser.add_argument("directory", type=Path, help="campaign (or sweep) directory")
    parser.add_argument("--json", action="store_true", help="machine-readable output (SI units)")
    parser.set_defaults(handler=_handle)


def summary_record(summary) -> dict:
    """A campaign summary dataset as plain JSON-ready data: attrs, failures by reason, and one entry per
    metric component (``max_abs_euler[roll]``) with its unit and statistics."""
    from shiftmass.simulation.statistics import METRIC_UNITS
    from shiftmass.simulation.storage import json_ready

    metrics = {}
    for name in METRIC_UNITS:
        variable = summary[name]
        for label, row in _component_rows(variable):
            entry = {statistic: json_ready(float(value)) for statistic, value in zip(summary["statistic"].values, row)}
            metrics[label] = {"unit": variable.attrs["units"], **entry, "n": int(entry["n"])}
    failures = dict(zip(summary["reason"].values.tolist(), summary["failures"].values.tolist()))
    return {**json_ready(dict(summary.attrs)), "failures": failures, "metrics": metrics}


def _component_rows(variable):
    """(``name[component]``, statistics row) for each component of a summary variable."""
    components = [dim for dim in variable.dims if dim != "statistic"]
    flat = variable.transpose(*components, "statistic").values.reshape(-1, variable.sizes["statistic"])
    labels = [variable.name] if not components else \
        [f"{variable.name}[{value}]" for value in variable[components[0]].values.tolist()]
    return zip(labels, flat)


def _print_table(console, record: dict, title: str) -> None:
    """Two tables (the statistics, then their bootstrap confidence intervals) and a footer."""
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    statistics = Table(title=escape(title), caption="3σ = mean + 3 std (ddof = 1)", box=box.SIMPLE_HEAD,
                       padding=(0, 1), pad_edge=False)
    intervals = Table(title="95 % confidence intervals (seeded bootstrap)", box=box.SIMPLE_HEAD, padding=(0, 1),
                      pad_edge=False)
    for table, headers in ((statistics, STATISTIC_COLUMNS), (intervals, INTERVAL_COLUMNS)):
        table.add_column("metric", no_wrap=True)
        table.add_column("unit", no_wrap=True)
        for header in headers:
            table.add_column(header, justify="right", no_wrap=True, min_width=8)
    for label, entry in record["metrics"].items():
        unit, factor = DISPLAY_UNITS.get(entry["unit"], (entry["unit"], 1.0))
        cell = {key: "–" if value is None else f"{value * factor:.3g}" for key, value in entry.items()
                if key not in ("unit", "n")}
        label = escape(label)
        statistics.add_row(label, unit, str(entry["n"]), cell["mean"], cell["std"], cell["three_sigma"],
                           cell["quantile_99_73"])
        intervals.add_row(label, unit, f"{cell['mean_ci_low']} … {cell['mean_ci_high']}",
                          f"{cell['three_sigma_ci_low']} … {cell['three_sigma_ci_high']}")
    console.print(statistics)
    console.print(intervals)
    failures = ", ".join(f"{count} × {reason}" for reason, count in record["failures"].items()) or "none"
    console.print(f"samples: {record['samples']} ({record['succeeded']} succeeded, {record['failed']} failed: "
                  f"{failures}); batches {record['batches_done']}/{record['batches']}; stabilisation threshold "
                  f"{math.degrees(record['stabilisation_threshold_rad']):g} deg; bootstrap seed "
                  f"{record['bootstrap_seed']}, {record['bootstrap_resamples']} resamples")
    if record["notes"]:
        console.print(f"note: {record['notes']}")


def _handle(args: argparse.Namespace) -> int:
    from rich.console import Console

    from shiftmass.simulation.campaign import SWEEP_FILE, summarize, summarize_sweep

    console = Console()
    if not console.is_terminal:
        console = Console(width=TABLE_WIDTH)  # files and pipes: wide enough for every column

    directory = args.directory
    if not directory.is_dir():
        raise FileNotFoundError(f"{directory}: no such campaign directory")
    if (directory / SWEEP_FILE).is_file():
        points = [{"directory": entry["directory"], "overrides": entry["overrides"], **summary_record(summary)}
                  for entry, summary in summarize_sweep(directory)]
        if args.json:
            print(json.dumps({"sweep": str(directory), "points": points}, indent=2))
            return 0
        for point in points:
            overrides = ", ".join(f"{key} = {value}" for key, value in point["overrides"].items())
            _print_table(console, point, f"{point['scenario']} — {overrides}")
        return 0
    record = summary_record(summarize(directory))
    if args.json:
        print(json.dumps(record, indent=2))
    else:
        _print_table(console, record, f"{record['scenario']} — {record['campaign']}")
    return 0
