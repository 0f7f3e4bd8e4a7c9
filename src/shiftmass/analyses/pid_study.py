"""The paper's 1-DOF study (section "Reduced model with one rotational degree-of-freedom", Figs. 5–6): a
10 cm sphere holding ψ = 0 with one mass moving along j under the yaw PID (bandwidth 4 ω_n, phase margin
30°), the truth C_D dispersed (normal 2.2 ± 0.22, Table 1), 4 orbits from the ideal attitude, 100 samples per
design point; the 3σ values (mean + 3 std) of the required shifting range (max |travel|, % of R) and of the
attitude error (max |ψ|), with 95 % bootstrap confidence intervals, versus altitude. Every sample counts: a
failed sample has no whole-run maximum (NaN, flagged in ``failed_sample``) and counts as exceeding every
value, so the 3σ value of its design point is +∞ (annotated on the plot, not computed from the others). The
data also hold the largest value, the 99 % order-statistic quantile and the Wilks 99 %/95 % tolerance bound
(NaN below the 299 samples it needs), and flag a 3σ value beyond the physical bound (the travel limit, 180°).

Not stated in the paper and chosen here: 10:30 LTAN SSO at the figures' altitudes, moderate activity,
co-rotation + HWM14 winds, travel limits ±0.9 R (so the requirement is measured, not clipped), dt = 1 s with
controller and driver at 1 Hz. Quick: 2 altitudes, 8 samples, 1 orbit.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import ALTITUDES_KM, EPOCH, LTAN_H, cell_statistics, map_altitudes, plural
from shiftmass.simulation.closed_loop import OUTPUT_AXES, output_arrays
from shiftmass.simulation.engine import prepare, run_sample
from shiftmass.simulation.scenario import parse_scenario

RADIUS = 0.1
MARKERS = ("o", "s", "^", "D", "v")
LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1)))
SAMPLES = 100
TRAVEL_OVER_RADIUS = 0.9  # travel limits ±0.9 R


def scenario_document(altitude_km: float, mass_fraction: float, d_p_over_radius: float, samples: int,
                      orbits: float, radius: float = RADIUS, profile: str = "paper") -> dict:
    """One design point of the 1-DOF study (sphere of ``radius`` m) starting from the uncertainty ``profile``
    (docs/uncertainty.md): "paper" is Table 1 as written; "realistic" adds the environment, mass-property,
    disturbance-torque and sensor uncertainty of the literature to the same keys."""
    return {
        "scenario": {"name": "pid_study", "description": "paper Figs. 5-6 design point", "profile": profile},
        "host": {"kind": "sphere", "radius_m": radius, "density_kg_m3": 500.0, "kappa": 0.1,
                 "d_p_over_radius": d_p_over_radius},
        "masses": [{"name": "y", "mass_fraction": mass_fraction, "axis": [0.0, 1.0, 0.0],
                    "travel_over_radius": [-TRAVEL_OVER_RADIUS, TRAVEL_OVER_RADIUS]}],
        "orbit": {"altitude_km": altitude_km, "ltan_h": LTAN_H, "epoch": str(EPOCH)[:19], "duration_orbits": orbits},
        "environment": {"activity": "moderate", "wind": "hwm14"},
        "aerodynamics": {"model": "fixed_cd", "cd": 2.2},
        "controller": {"kind": "pid_yaw", "rate_hz": 1.0, "bandwidth_factor": 4.0, "phase_margin_deg": 30.0},
        "driver": {"rate_hz": 1.0},
        "integrator": {"dt_s": 1.0},
        "outputs": {"interval_s": 60.0},
        "campaign": {"samples": samples, "seed": 5},
        "dispersions": {"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22}},
    }


def sweep(parameter: str, values, fixed: dict, quick: bool, altitudes=None, samples: int | None = None,
          profile: str = "paper") -> xr.Dataset:
    """Run the design points ``parameter`` ∈ ``values`` (mass_fraction, d_p_over_radius or radius (m); the others
    taken from ``fixed``, the radius defaulting to 10 cm) at every altitude; per-sample maxima and their 3σ
    statistics. The shifting range is in % of each point's own radius. The altitudes are independent
    computations (``common.map_altitudes``)."""
    altitudes = altitudes if altitudes is not None else ((300.0, 400.0) if quick else ALTITUDES_KM)
    default_samples, orbits = (8, 1.0) if quick else (SAMPLES, 4.0)
    samples = default_samples if samples is None else samples
    points = design_points(parameter, values, fixed)
    results = _per_altitude(points, tuple(altitudes), samples, orbits, profile)  # once: the runs of every altitude
    travel, error, failed = (np.stack([result[n] for result in results], axis=1) for n in range(3))
    travel_bound = 100.0 * TRAVEL_OVER_RADIUS
    dims = (parameter, "altitude")
    data = {"shifting_range": ((*dims, "sample"), travel, {"units": "percent of R", "long_name": "max |travel|",
                                                          "physical_bound": travel_bound}),
            "attitude_error": ((*dims, "sample"), error, {"units": "degree", "long_name": "max |yaw|",
                                                         "physical_bound": 180.0}),
            "failed_sample": ((*dims, "sample"), failed,
                              {"long_name": "flagged by the engine (NaN maxima; counted as exceeding every value)"}),
            "failed": (dims, failed.sum(axis=-1), {"units": "1", "long_name": "samples flagged by the engine"})}
    for name in ("shifting_range", "attitude_error"):
        cells = cell_statistics(data[name][1].reshape(-1, samples), failed.reshape(-1, samples))
        rows = [cells[i * len(altitudes):(i + 1) * len(altitudes)] for i in range(len(values))]

        def table(statistic: str) -> np.ndarray:
            return np.array([[cell[statistic] for cell in point] for point in rows])

        attrs = data[name][2]
        units, bound = attrs["units"], attrs["physical_bound"]
        three = table("three_sigma")
        data[f"{name}_3sigma"] = (dims, three, {"units": units, "long_name": f"mean + 3 std of {name} over all "
                                                "samples (the paper's 3σ value; +inf if a sample failed)"})
        data[f"{name}_3sigma_ci"] = ((*dims, "bound"), np.stack([table("three_sigma_ci_low"),
                                                                  table("three_sigma_ci_high")], axis=-1),
                                     {"units": units, "long_name": "95 % bootstrap CI of the 3σ value"})
        data[f"{name}_3sigma_exceeds_bound"] = (dims, three > bound,
                                                {"long_name": f"3σ value beyond the physical bound {bound:g} {units}"})
        data[f"{name}_max"] = (dims, np.max(np.where(failed, np.inf, data[name][1]), axis=-1),
                               {"units": units, "long_name": f"largest {name} of all samples (+inf if one failed)"})
        data[f"{name}_quantile_99"] = (dims, table("quantile_99"),
                                       {"units": units, "long_name": "empirical 99 % quantile (order statistic)"})
        data[f"{name}_tolerance_99_95"] = (dims, table("tolerance_99_95"),
                                           {"units": units, "long_name": "99 % of runs below with 95 % confidence "
                                                                         "(Wilks; NaN below 299 samples)"})
    return xr.Dataset(data, coords={parameter: np.asarray(values, dtype=float),
                                    "altitude": ("altitude", np.array(altitudes), {"units": "km"}),
                                    "sample": np.arange(samples), "bound": ["low", "high"]},
                      attrs={"samples": samples, "orbits_per_run": orbits, "profile": profile,
                             **{f"fixed_{k}": v for k, v in fixed.items()},
                             "caption": _caption(parameter, values, fixed, altitudes, samples, orbits)})


def design_points(parameter: str, values, fixed: dict) -> tuple[tuple[float, float, float], ...]:
    """(mass fraction, d_p / R, radius in m) of each design point ``parameter`` ∈ ``values``, the rest ``fixed``."""
    points = []
    for value in values:
        settings = {**fixed, parameter: value}
        points.append((float(settings["mass_fraction"]), float(settings["d_p_over_radius"]),
                       float(settings.get("radius", RADIUS))))
    return tuple(points)


class _JointSweeps:
    """The design points of the sweeps of one :func:`joint_sweeps` block and their runs, per (altitudes, samples,
    orbits, profile): computed once by the first sweep that needs them, waited for by the others."""

    def __init__(self, points: tuple) -> None:
        self.points = points
        self.lock = threading.Lock()
        self.results: dict = {}

    def per_altitude(self, key: tuple) -> list:
        altitudes, samples, orbits, profile = key
        with self.lock:
            entry = self.results.get(key)
            owner = entry is None
            if owner:
                entry = self.results[key] = [threading.Event(), None]
        if owner:
            try:
                entry[1] = map_altitudes(partial(sweep_points, points=self.points, samples=samples, orbits=orbits,
                                                 profile=profile), altitudes)
            finally:
                entry[0].set()
        else:
            map_altitudes(sweep_points, [])  # nothing to queue: tells a pool's mapper this analysis has queued its part
            entry[0].wait()
        if entry[1] is None:
            raise RuntimeError("the joint sweep of these design points failed in the analysis that ran it")
        return entry[1]


_JOINT: list[_JointSweeps] = []  # the active joint_sweeps blocks, innermost last


@contextmanager
def joint_sweeps(*specs):
    """Within the block, :func:`sweep` computes the design points of every sweep ``(parameter, values, fixed)`` in
    ``specs`` together, at every altitude (sample i of all of them in a row: one environment track and one set
    of a sample's shared pieces for all, and a design point common to two sweeps run once), and serves each
    sweep its own points from those runs — the same bits as each sweep alone (tests/test_track_sharing.py).
    ``shiftmass reproduce`` runs Figs. 5 and 6 this way; the sweeps may run in threads of this process."""
    _JOINT.append(_JointSweeps(tuple(dict.fromkeys(point for spec in specs for point in design_points(*spec)))))
    try:
        yield
    finally:
        _JOINT.pop()


def _per_altitude(points: tuple, altitudes: tuple, samples: int, orbits: float, profile: str) -> list:
    """[(travel, error, failed), each (len(points), samples)] per altitude (:func:`sweep_points` on the altitude
    mapper), from the joint computation of an enclosing :func:`joint_sweeps` when it holds these points."""
    joint = next((entry for entry in reversed(_JOINT) if set(points) <= set(entry.points)), None)
    if joint is None:
        return map_altitudes(partial(sweep_points, points=points, samples=samples, orbits=orbits, profile=profile),
                             altitudes)
    rows = [joint.points.index(point) for point in points]
    return [tuple(array[rows] for array in result)
            for result in joint.per_altitude((altitudes, samples, orbits, profile))]


def sweep_points(altitude: float, points: tuple, samples: int, orbits: float,
                 profile: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(max |travel| in % of R, max |ψ| in degrees, failed), each (len(points), samples), of the design points
    (mass fraction, d_p / R, radius) at ``altitude`` (km); a failed sample has NaN maxima."""
    shape = (len(points), samples)
    travel, error, failed = np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape, dtype=bool)
    yaw = OUTPUT_AXES.index("yaw")
    prepared = []
    for i, (mass_fraction, d_p, radius) in enumerate(points):
        scenario = parse_scenario(scenario_document(altitude, mass_fraction, d_p, samples, orbits, radius, profile),
                                  source="pid_study")
        prepared.append((i, radius, scenario, prepare(scenario)))
    # sample k of every design point in a row: they share the environment track (the same epoch, orbit phase
    # and activity draws at this altitude; the engine keeps the last tracks it computed)
    for k in range(samples):
        for i, radius, scenario, context in prepared:
            run, result = run_sample(scenario, k, context)
            if result.status != 0:  # no whole-run maximum: flagged, counted as exceeding
                failed[i, k] = True
                continue
            outputs = output_arrays(run.plant, result)
            travel[i, k] = 100.0 * float(np.abs(outputs["travel"]).max()) / radius
            error[i, k] = float(np.degrees(np.abs(outputs["euler"][:, yaw]).max()))
    return travel, error, failed


def _caption(parameter: str, values, fixed: dict, altitudes, samples: int, orbits: float) -> str:
    """What a design-point sweep ran, for the figure's caption block."""
    shown = {"mass_fraction": ("m/M", 100.0, " %"), "d_p_over_radius": ("d_p", 100.0, " % of R"),
             "radius": ("R", 100.0, " cm")}
    def describe(name, value):
        label, scale, unit = shown[name]
        return f"{label} = {scale * value:g}{unit}"
    settings = "; ".join([f"{shown[parameter][0]} ∈ {{{', '.join(f'{shown[parameter][1] * v:g}' for v in values)}}}"
                          f"{shown[parameter][2]}"] + [describe(k, v) for k, v in fixed.items() if k in shown])
    radius = fixed.get("radius", RADIUS) if parameter != "radius" else None
    size = f"{100 * radius:g} cm sphere" if radius else "spheres"
    return (f"What was run: the 1-DOF yaw study (one mass along j, yaw PID with crossover 4 ω_n and phase margin 30°, "
            f"Eqs. 38–42) on a {size}, {settings}; {', '.join(f'{a:g}' for a in altitudes)} km, "
            f"{plural(samples, 'sample')} × {plural(orbits, 'orbit')} per point from ψ = 0, ψ̇ = 0; truth C_D "
            "normal 2.2 ± 0.22 (Table 1); NRLMSISE-00 moderate activity, co-rotation + HWM14 winds, 10:30 LTAN SSO, "
            f"epoch {str(EPOCH)[:10]} (the realistic profile disperses these, see below); dt = 1 s, controller and "
            "driver at 1 Hz.\n"
            "Statistics: 3σ = mean + 3 std over all samples (the paper's; +inf when a sample failed), error bars "
            "95 % seeded bootstrap; the data also hold the 99 % order-statistic quantile and the Wilks 99 %/95 % "
            "tolerance bound.\nOpen choices: travel limits ±0.9 R (so the requirement is measured, not clipped), "
            "the orbit, epoch and activity.")


def profile_caption(data: xr.Dataset) -> str:
    """What was run: the profile and what it disperses (docs/uncertainty.md)."""
    runs = f"{int(data.attrs['samples'])} samples × {data.attrs['orbits_per_run']:g} orbits per point"
    if data.attrs["profile"] == "paper":
        return (f"Profile \"paper\" (Table 1 as written): truth C_D normal 2.2 ± 0.22, controller Ĉ_D = 2.2; one epoch "
                f"(June solstice 2024), moderate activity, NRLMSISE-00 + HWM14, aerodynamic torque only, perfect "
                f"sensors and mass properties; {runs}.")
    return (f"Profile \"realistic\" (docs/uncertainty.md): truth C_D 2.2 ± 0.22; epoch over a year, orbit phase, F10.7a "
            f"70–220 with daily ratio 1 ± 0.1, log-normal Ap; truth density ×log-normal(1, 0.15), NRLMSIS 2.1 for half "
            f"the samples, HWM14 wind × (1 ± 0.5); host CoM offset 0.5 mm, inertia 5 %, rail tilt ≤ 0.5°; gravity "
            f"gradient, residual dipole 5e-4 A·m² per axis, solar pressure with eclipse (the travel includes their "
            f"compensation); star tracker, gyro, magnetometer, 10 µm encoder, 0.5 s driver lag; the controller keeps "
            f"its nominal estimate; {runs}.")


def plot(data: xr.Dataset, parameter: str, label, title: str, path: Path) -> None:
    """(a) 3σ shifting range (% of R) and (b) 3σ attitude error (deg) versus altitude, one curve per value."""
    figure = Figure(figsize=(11.0, 4.6), layout="constrained")
    panels = figure.subplots(1, 2)
    values = data[parameter].values
    dodge = 2.0 * (np.arange(len(values)) - 0.5 * (len(values) - 1))  # km: curves that coincide stay visible
    for panel, name, ylabel in ((panels[0], "shifting_range", "shifting range, 3σ (% of R)"),
                                (panels[1], "attitude_error", "attitude error |ψ|, 3σ (deg)")):
        for index, value in enumerate(values):
            point = data.sel({parameter: value})
            y = point[f"{name}_3sigma"].values
            bounds = point[f"{name}_3sigma_ci"].values
            shown = np.isfinite(y)  # +inf: a failed sample, annotated instead of dropped
            line = panel.errorbar(point.altitude.values[shown] + dodge[index], y[shown],
                                  yerr=[y[shown] - bounds[shown, 0], bounds[shown, 1] - y[shown]],
                                  marker=MARKERS[index % len(MARKERS)], linestyle=LINESTYLES[index % len(LINESTYLES)],
                                  capsize=3, label=label(value))
            for x, count in zip(point.altitude.values, point["failed"].values):
                if count:
                    panel.annotate(f"{int(count)} failed: 3σ undefined", (x, np.nanmax(np.where(shown, y, np.nan),
                                                                                       initial=0.0)),
                                   fontsize=7, color=line[0].get_color(), ha="center")
        three = data[f"{name}_3sigma"].values
        if len(values) > 1 and np.all(np.isfinite(three)) and np.all(np.ptp(three, axis=0) < 0.02 * np.mean(three, axis=0)):
            panel.text(0.02, 0.97, f"the {len(values)} curves coincide (within 2 %);\nshifted by ±{np.max(dodge):g} km to "
                                   "stay visible", transform=panel.transAxes, va="top", fontsize=8)
        bound = data[name].attrs["physical_bound"]
        if bool(data[f"{name}_3sigma_exceeds_bound"].any()):
            panel.axhline(bound, color="red", lw=0.8, ls="--", label=f"physical bound {bound:g} (3σ beyond it)")
        panel.set(xlabel="altitude (km)", ylabel=ylabel)
        panel.grid(alpha=0.3)
        panel.legend()
    panels[0].set_title("(a) shifting range")
    panels[1].set_title("(b) attitude error")
    figure.suptitle(f"{title}: {plural(int(data.attrs['samples']), 'sample')} × "
                    f"{plural(float(data.attrs['orbits_per_run']), 'orbit')} per point, error bars 95 % bootstrap CI")
    figure.savefig(path, dpi=150)
