"""The design-space chart of ``shiftmass size`` (issue 14), drawn from the dataset of evaluated designs
(``simulation.sizing.evaluations_dataset``) and written next to it: ``size.nc`` + ``size.png`` with the
caption block under the plot (``common.write_figure``).

(a) the first design variable versus altitude: every evaluated design (feasible ●, violating ×), the answer
per altitude with the feasible region above it (feasibility grows with the variable: checked by the
search), the linear estimates of the smallest mass fraction (static balance, Eq. 37; linear closed loop,
Eqs. 38–42) and contours of the linear closed loop's travel (mm) when the variable is a mass fraction.
(b) with two design variables: the frontier per altitude (the smallest feasible first value for each
second value; feasible above and right of it) and the answer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.ticker import ScalarFormatter

from shiftmass.analyses.common import write_figure

LABELS = {
    "mass_fraction": ("m/M_host", 100.0, "%"),
    "mass_kg": ("m", 1e3, "g"),
    "travel_over_radius": ("travel ±s/R", 1.0, "–"),
    "travel_m": ("travel ±s", 1e3, "mm"),
    "crossover_factor": ("PID crossover / ω_n", 1.0, "–"),
    "closed_loop_bandwidth_factor": ("closed-loop bandwidth / ω_n", 1.0, "–"),
    "max_speed_m_s": ("driver speed limit", 1e3, "mm/s"),
    "max_accel_m_s2": ("driver acceleration limit", 1e3, "mm/s²"),
}


def axis_label(key: str) -> tuple[str, float]:
    """(label with units, scale from the scenario value) of a design-variable key."""
    name = key.rsplit(".", 1)[-1]
    if name in LABELS:
        text, scale, unit = LABELS[name]
        return f"{text} ({unit}) [{key}]", scale
    return key, 1.0


def plot_design_space(data: xr.Dataset, path: Path) -> None:
    """Panels (a) and, with two variables, (b) of the module docstring, into ``path`` (PNG)."""
    two = "variable_2" in data.attrs
    figure = Figure(figsize=(13.0 if two else 7.8, 5.2), layout="constrained")
    panels = figure.subplots(1, 2 if two else 1, squeeze=False)[0]
    axes = panels[0]
    label, scale = axis_label(data.attrs["variable"])
    altitude = data.altitude.values
    answer = data.answer.values * scale
    top = float(np.nanmax(data.value.values)) * scale
    if "grid" in data.coords:
        top = float(data.grid.values[-1]) * scale
    shown = np.isfinite(answer) & data.monotone.values.astype(bool)  # non-monotone: no region is implied
    if shown.any():
        axes.fill_between(altitude, np.where(shown, answer, top), top, where=shown, color="tab:green", alpha=0.12,
                          step=None, label="feasible region (monotone: above the answer)")
    feasible = data.feasible.values
    axes.scatter(data.altitude_km.values[feasible], data.value.values[feasible] * scale, marker="o",
                 color="tab:green", label="evaluated: meets every requirement", zorder=3)
    axes.scatter(data.altitude_km.values[~feasible], data.value.values[~feasible] * scale, marker="x",
                 color="tab:red", label="evaluated: violates a requirement", zorder=3)
    axes.plot(altitude, answer, color="k", lw=1.4, marker="s", mfc="none",
              label="answer (smallest by the objective)" if not two else "answer's first variable")
    for name, style, text in (("static_min_fraction", ":", "linear: static balance (Eq. 37), rails only"),
                              ("linear_min_fraction", "--", "linear: closed loop (Eqs. 38–42), rails only")):
        if name in data and data.attrs["variable"].endswith("mass_fraction"):
            axes.plot(altitude, data[name].values * scale, color="tab:blue", ls=style, label=text)
    if "linear_travel" in data and data.attrs["variable"].endswith("mass_fraction") and altitude.size > 1:
        travel_mm = 1e3 * data.linear_travel.values.T
        lines = axes.contour(altitude, data.fraction.values * scale, travel_mm, levels=_levels(travel_mm),
                             colors="tab:purple", linewidths=0.7, alpha=0.8)
        axes.clabel(lines, fmt="%g mm", fontsize=7)
        axes.plot([], [], color="tab:purple", lw=0.7, label="linear closed-loop travel, nominal run (mm)")
        rails = 1e3 * float(data.linear_travel.attrs.get("travel_limit_m", np.nan))
        if travel_mm.min() < rails < travel_mm.max():
            axes.contour(altitude, data.fraction.values * scale, travel_mm, levels=[rails], colors="tab:purple",
                         linewidths=1.6, linestyles="-.")
            axes.plot([], [], color="tab:purple", lw=1.6, ls="-.", label=f"linear travel = rails (±{rails:g} mm)")
        axes.set_yscale("log")
        axes.yaxis.set_major_formatter(ScalarFormatter())
        axes.yaxis.set_minor_formatter(ScalarFormatter())
        values = np.concatenate([data.value.values, data.fraction.values[[0, -1]]]) * scale
        axes.set_ylim(0.8 * np.nanmin(values), 1.3 * np.nanmax(values))
    axes.set(xlabel="altitude (km)", ylabel=label, title="(a) design variable vs altitude")
    axes.grid(alpha=0.3, which="both")
    axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if two:
        _frontier_panel(panels[1], data)
    figure.suptitle(f"{data.attrs['requirements']} — {100 * data.attrs['coverage']:g} % of runs, "
                    f"{100 * data.attrs['confidence']:g} % confidence (Wilks); failed samples count as violations",
                    fontsize=10)
    figure.savefig(path, dpi=150)


def _levels(travel_mm: np.ndarray) -> list[float]:
    finite = travel_mm[np.isfinite(travel_mm)]
    candidates = [0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500]
    levels = [v for v in candidates if finite.min() < v < finite.max()]
    return levels or [float(np.median(finite))]


def _frontier_panel(axes, data: xr.Dataset) -> None:
    label, scale = axis_label(data.attrs["variable"])
    label_2, scale_2 = axis_label(data.attrs["variable_2"])
    second = data.second.values * scale_2
    for index, altitude in enumerate(data.altitude.values):
        frontier = data.frontier.values[index] * scale
        line, = axes.step(second, frontier, where="mid", lw=1.3, label=f"{altitude:g} km: frontier")
        here = data.altitude_km.values == altitude
        feasible = data.feasible.values & here
        axes.scatter(data.value_2.values[feasible] * scale_2, data.value.values[feasible] * scale, marker="o",
                     color=line.get_color(), s=18)
        axes.scatter(data.value_2.values[here & ~data.feasible.values] * scale_2,
                     data.value.values[here & ~data.feasible.values] * scale, marker="x", color=line.get_color(), s=18)
        if np.isfinite(data.answer.values[index]):
            axes.plot(data.answer_2.values[index] * scale_2, data.answer.values[index] * scale, marker="*", ms=13,
                      color=line.get_color(), mec="k")
    axes.plot([], [], "k*", ms=10, label="answer (least objective)")
    axes.set(xlabel=label_2, ylabel=label, title="(b) frontier: feasible above and right (● met, × violated)")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7)


def write_design_space(data: xr.Dataset, out_dir: Path) -> list[Path]:
    """``size.png`` (with the dataset's caption block under it) and ``size.nc`` in ``out_dir``."""
    return write_figure(Path(out_dir), "size", data, plot_design_space)
