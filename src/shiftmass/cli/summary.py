"""``shiftmass summary DIR [--json]``: statistics of a campaign (or of every design point of a sweep).

Every sample counts (docs/campaigns.md, "Statistics"): per metric ``n_total``, ``n_failed``, ``n_censored``;
bounded quantities by order statistics (median, ``quantile_99`` with its distribution-free interval, the
Wilks bound ``tolerance_99_95``) and the paper's ``three_sigma`` (labelled, flagged beyond the physical
bound); the stabilisation time by Kaplan–Meier (``fraction_settled``, ``km_median``, ``km_q90``).
The table shows angles in degrees and travel in millimetres; ``--json`` gives the same numbers in SI
units (rad, m, N·m·s, s). A JSON value is ``null`` where it is not a finite number; ``null_because`` says
why (not reached by the run length, falls on a failed sample, too few samples).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

DISPLAY_UNITS = {"rad": ("deg", math.degrees(1.0)), "m": ("mm", 1e3)}
TABLE_WIDTH = 140  # characters, when the output is not a terminal
THREE_SIGMA_LABEL = "mean + 3 std (ddof = 1) over all samples: the paper's 3σ value, not a quantile"


def register(subparsers) -> None:
    parser = subparsers.add_parser("summary", help="statistics of a campaign or sweep directory")
    parser.add_argument("directory", type=Path, help="campaign (or sweep) directory")
    parser.add_argument("--json", action="store_true", help="machine-readable output (SI units)")
    parser.set_defaults(handler=_handle)


def summary_record(summary) -> dict:
    """A campaign summary dataset as plain JSON-ready data: attrs, failures by reason, and one entry per
    metric component (``max_abs_euler[roll]``) with its unit and statistics (docs/campaigns.md)."""
    from shiftmass.simulation.statistics import METRIC_UNITS, TIME_TO_EVENT_METRICS
    from shiftmass.simulation.storage import json_ready

    metrics = {}
    for name in METRIC_UNITS:
        variable = summary[name]
        for label, row in _component_rows(variable):
            values = dict(zip(summary["statistic"].values.tolist(), (float(value) for value in row)))
            entry = _time_entry(values, summary.attrs) if name in TIME_TO_EVENT_METRICS else \
                _bounded_entry(values, summary.attrs)
            metrics[label] = {"unit": variable.attrs["units"], **entry}
    failures = dict(zip(summary["reason"].values.tolist(), summary["failures"].values.tolist()))
    return {**json_ready(dict(summary.attrs)), "failures": failures, "metrics": metrics}


def _number(value: float):
    return float(value) if math.isfinite(value) else None


def _quantity(values: dict, names: dict, why_infinite: str, why_nan: str) -> dict:
    """{field: number | None} for ``names`` ({field: statistic}), with ``null_because`` for the nulls."""
    entry = {field: _number(values[statistic]) for field, statistic in names.items()}
    reasons = {field: why_infinite if math.isinf(values[statistic]) else why_nan
               for field, statistic in names.items() if entry[field] is None}
    return {**entry, **({"null_because": reasons} if reasons else {})}


def _counts(values: dict) -> dict:
    return {key: int(values[key]) for key in ("n_total", "n_failed", "n_censored")}


def _bounded_entry(values: dict, attrs: dict) -> dict:
    failed = "falls on a failed sample (it exceeds every requirement)"
    needed = int(values["tolerance_99_95_n_needed"])
    bound = values["physical_bound"]
    three_sigma = _quantity(values, {"value": "three_sigma", "ci_low": "three_sigma_ci_low",
                                     "ci_high": "three_sigma_ci_high"}, "a failed sample makes the mean infinite",
                            "undefined (fewer than 2 samples)")
    three_sigma.update({"label": THREE_SIGMA_LABEL, "physical_bound": _number(bound),
                        "exceeds_physical_bound": bool(values["three_sigma_exceeds_bound"] == 1.0)})
    return {
        "kind": "bounded", **_counts(values),
        "median": _quantity(values, {"value": "median"}, failed, "no samples"),
        "quantile_99": {**_quantity(values, {"value": "quantile_99", "ci_low": "quantile_99_ci_low",
                                             "ci_high": "quantile_99_ci_high"}, failed,
                                    "too few samples for a distribution-free bound"),
                        "probability": attrs["coverage"], "confidence": attrs["confidence"]},
        "tolerance_99_95": {**_quantity(values, {"value": "tolerance_99_95"}, failed,
                                        f"needs at least {needed} samples"),
                            "coverage": attrs["coverage"], "confidence": attrs["confidence"], "n_needed": needed},
        "three_sigma": three_sigma,
        "mean": _number(values["mean"]), "std": _number(values["std"]),
    }


def _time_entry(values: dict, attrs: dict) -> dict:
    run_length = values["run_length"]
    beyond = f"not reached within the run: > {run_length:g} s"
    needed = int(values["tolerance_99_95_n_needed"])

    def km(name: str) -> dict:
        return _quantity(values, {"value": name, "ci_low": f"{name}_ci_low", "ci_high": f"{name}_ci_high"}, beyond,
                         "no samples")

    return {
        "kind": "time_to_event", **_counts(values), "run_length": _number(run_length),
        "fraction_settled": _quantity(values, {"value": "fraction_settled", "ci_low": "fraction_settled_ci_low",
                                               "ci_high": "fraction_settled_ci_high"}, "", "no samples"),
        "km_median": km("km_median"), "km_q90": km("km_q90"),
        "tolerance_99_95": {**_quantity(values, {"value": "tolerance_99_95"}, beyond + " or a failed sample",
                                        f"needs at least {needed} samples"),
                            "coverage": attrs["coverage"], "confidence": attrs["confidence"], "n_needed": needed},
        "confidence": attrs["confidence"],
    }


def _component_rows(variable):
    """(``name[component]``, statistics row) for each component of a summary variable."""
    components = [dim for dim in variable.dims if dim != "statistic"]
    flat = variable.transpose(*components, "statistic").values.reshape(-1, variable.sizes["statistic"])
    labels = [variable.name] if not components else \
        [f"{variable.name}[{value}]" for value in variable[components[0]].values.tolist()]
    return zip(labels, flat)


def _text(quantity: dict, field: str, factor: float, infinite: str) -> str:
    """A table cell: the number, ``infinite`` where the value is +∞ (failed sample / beyond the run), – else."""
    value = quantity.get(field)
    if value is not None:
        return f"{value * factor:.3g}"
    reason = quantity.get("null_because", {}).get(field, "")
    return infinite if reason.startswith(("falls", "a failed", "not reached")) else "–"


def _interval(quantity: dict, factor: float, infinite: str) -> str:
    return f"{_text(quantity, 'ci_low', factor, infinite)} … {_text(quantity, 'ci_high', factor, infinite)}"


def _print_table(console, record: dict, title: str) -> None:
    """The bounded quantities, the time-to-event table (Kaplan–Meier), and a footer."""
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    coverage, confidence = 100 * record["coverage"], 100 * record["confidence"]
    bounded = Table(title=escape(title), box=box.SIMPLE_HEAD, padding=(0, 1), pad_edge=False,
                    caption=f"every sample counts; failed = a failed sample (exceeds every requirement); "
                            f"q{coverage:g} CI: distribution-free {confidence:g} % interval; tol: {coverage:g} % "
                            f"of runs below it with {confidence:g} % confidence (Wilks, needs n ≥ "
                            f"{record['tolerance_samples_needed']}); 3σ = {THREE_SIGMA_LABEL}; ! beyond the "
                            "physical bound")
    events = Table(title="time to event (right-censored at the run length, Kaplan–Meier)", box=box.SIMPLE_HEAD,
                   padding=(0, 1), pad_edge=False,
                   caption=f"> T: not reached within the run; intervals {confidence:g} % (exact binomial for the "
                           "fraction, log-log band for the quantiles); failed samples never settle")
    for header in ("metric", "unit", "n", "failed", "median", f"q{coverage:g}", f"q{coverage:g} CI", "tol",
                   "3σ (paper)", "bound"):
        bounded.add_column(header, justify="left" if header in ("metric", "unit") else "right", no_wrap=True)
    for header in ("metric", "unit", "n", "failed", "unsettled", "settled", "median", "median CI", "q90", "q90 CI",
                   "tol"):
        events.add_column(header, justify="left" if header in ("metric", "unit") else "right", no_wrap=True)
    for label, entry in record["metrics"].items():
        unit, factor = DISPLAY_UNITS.get(entry["unit"], (entry["unit"], 1.0))
        if entry["kind"] == "time_to_event":
            unit, factor = "h", 1.0 / 3600.0
            beyond = f"> {entry['run_length'] * factor:.3g}" if entry["run_length"] is not None else "> T"
            settled = entry["fraction_settled"]
            events.add_row(escape(label), unit, str(entry["n_total"]), str(entry["n_failed"]),
                           str(entry["n_censored"]),
                           f"{_text(settled, 'value', 100, '–')} % ({_interval(settled, 100, '–')})",
                           _text(entry["km_median"], "value", factor, beyond), _interval(entry["km_median"], factor, beyond),
                           _text(entry["km_q90"], "value", factor, beyond), _interval(entry["km_q90"], factor, beyond),
                           _text(entry["tolerance_99_95"], "value", factor, beyond))
            continue
        three_sigma = entry["three_sigma"]
        sigma_text = _text(three_sigma, "value", factor, "failed") + ("!" if three_sigma["exceeds_physical_bound"] else "")
        bound = three_sigma["physical_bound"]
        bounded.add_row(escape(label), unit, str(entry["n_total"]), str(entry["n_failed"]),
                        _text(entry["median"], "value", factor, "failed"),
                        _text(entry["quantile_99"], "value", factor, "failed"),
                        _interval(entry["quantile_99"], factor, "failed"),
                        _text(entry["tolerance_99_95"], "value", factor, "failed"), sigma_text,
                        "–" if bound is None else f"{bound * factor:.3g}")
    console.print(bounded)
    console.print(events)
    failures = ", ".join(f"{count} × {reason}" for reason, count in record["failures"].items()) or "none"
    console.print(f"samples: {record['samples']} ({record['succeeded']} succeeded, {record['failed']} failed: "
                  f"{failures}); batches {record['batches_done']}/{record['batches']}; run length "
                  f"{record['run_length_s'] / 3600.0:.3g} h; stabilisation threshold "
                  f"{math.degrees(record['stabilisation_threshold_rad']):g} deg; 3σ bootstrap seed "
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
