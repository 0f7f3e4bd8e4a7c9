"""Fig. 8 as the model sees it: the modelled 3U Shift-Mass Sat drawn from its scenario (the one of Fig. 9),
so a reader can check the geometry the simulations use.

Three orthographic views (side x–z, top x–y, end y–z, body axes B0 with the origin at the host CoM, roll i
along the flight direction): the box with its 1U divisions, the three mass rails with their travel, the
masses at home, the host CoM, the system CoM with the masses at home, and the centre of pressure for the
flow along −i (zero flow angles), computed from the same Sentman panel model the plant flies (the central
axis of the aerodynamic wrench: the point of the force line closest to the box centre). An inset draws the
few-millimetre scale around the CoM: the CoM offset from the roll axis through the centre of pressure, and
the ±authority each mass has on the system CoM (m · travel/2 / M_tot).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import write_figure
from shiftmass.analyses.fig9_cubesat import scenario_document
from shiftmass.models.aero.gas import SurfaceInteraction, flow_terms
from shiftmass.models.aero.panels import box
from shiftmass.models.environment.atmosphere import SPECIES
from shiftmass.simulation.cubesat import control_authority
from shiftmass.simulation.scenario import build_mass_system, parse_scenario

CoP_SPEED_M_S = 7730.0
"""Relative speed of the CoP evaluation (≈ circular speed at 300 km)."""
CoP_TEMPERATURE_K = 1000.0
"""Neutral temperature of the CoP evaluation (moderate activity, 300 km)."""
AXES = ("i (roll)", "j (pitch)", "k (yaw)")
VIEWS = ((0, 2, "(a) side view, x–z"), (0, 1, "(b) top view, x–y"), (1, 2, "(c) end view from +i, y–z"))


def centre_of_pressure(size, centre, accommodation: float = 0.9) -> np.ndarray:
    """Centre of pressure (m, B0) for the flow along −i: the point of the aerodynamic force line closest to the
    box centre, from the Sentman panel force and torque about the centre (atomic oxygen, 300 km conditions)."""
    body = box(size, centre)
    density = np.zeros(len(SPECIES))
    density[SPECIES.index("O")] = 1.0e15
    terms = flow_terms(CoP_SPEED_M_S, CoP_TEMPERATURE_K, density,
                       SurfaceInteraction(accommodation=accommodation, wall_temperature=300.0))
    force, torque = body.force_torque(np.array([-1.0, 0.0, 0.0]), 1.0, terms, about=centre)
    return np.asarray(centre, dtype=float) + np.cross(force, torque) / float(force @ force)


def compute(quick: bool = False) -> xr.Dataset:
    """Geometry of the modelled CubeSat (m, B0): box, rails, homes, CoMs, CoP and authorities."""
    scenario = parse_scenario(scenario_document(1.0), source="fig9_cubesat")
    system = build_mass_system(scenario)
    size = np.asarray(scenario.host.size, dtype=float)
    centre = np.asarray(system.host.reference_point, dtype=float)
    masses = system.masses
    homes = np.array([m.home for m in masses])
    start = np.array([m.position(m.s_min) for m in masses])
    end = np.array([m.position(m.s_max) for m in masses])
    system_com = (system.host.mass * np.zeros(3) + sum(m.mass * m.home for m in masses)) / system.total_mass
    cop = centre_of_pressure(size, centre)
    authority = control_authority(system)
    metre = {"units": "m"}
    caption = (
        "What was drawn: the host, rails and masses of the Fig. 9 scenario (examples/lqr_cubesat.toml uses the "
        f"same vehicle), read from the scenario objects the engine builds: box {' × '.join(f'{e:g}' for e in size)} m, "
        f"host {system.host.mass:g} kg, three {1e3 * masses[0].mass:.0f} g masses with "
        f"{1e3 * (masses[0].s_max - masses[0].s_min):.0f} mm travel (total {system.total_mass:.3f} kg).\n"
        f"Centre of pressure (Sentman panels, flow along −i, σ_a = 0.9): {1e3 * (cop[0] - 0):+.1f} mm along i from the "
        f"host CoM; the CoM leads it (stable). CoM offset from the roll axis through the CoP: "
        f"({1e3 * -cop[1]:+.1f}, {1e3 * -cop[2]:+.1f}) mm in (j, k), chosen to give the paper's steady mass bias; "
        f"authority of each mass on the system CoM ±{1e3 * authority[0]:.2f} mm (the paper's 1.82 mm; host mass "
        "chosen for it).")
    return xr.Dataset(
        {
            "box_size": ("axis", size, metre),
            "box_centre": ("axis", centre, {**metre, "long_name": "geometric centre of the box, B0"}),
            "rail_start": (("mass", "axis"), start, {**metre, "long_name": "mass position at s_min"}),
            "rail_end": (("mass", "axis"), end, {**metre, "long_name": "mass position at s_max"}),
            "home": (("mass", "axis"), homes, {**metre, "long_name": "mass home position"}),
            "mass_kg": ("mass", np.array([m.mass for m in masses]), {"units": "kg"}),
            "host_com": ("axis", np.zeros(3), {**metre, "long_name": "host CoM (origin of B0)"}),
            "system_com_home": ("axis", system_com, {**metre, "long_name": "system CoM, masses at home"}),
            "centre_of_pressure": ("axis", cop, {**metre, "long_name": "CoP for the flow along -i (Sentman panels)"}),
            "control_authority": ("mass", authority, {**metre, "long_name": "CoM shift from mid-travel to an end"}),
        },
        coords={"axis": ["i", "j", "k"], "mass": [m.name for m in masses]},
        attrs={"title": "Fig. 8: the modelled 3U Shift-Mass Sat", "scenario_toml": scenario.to_toml(),
               "caption": caption},
    )


def _box_outline(panel, data: xr.Dataset, a: int, b: int) -> None:
    size, centre = data.box_size.values, data.box_centre.values
    low = 1e3 * (centre - size / 2)
    high = 1e3 * (centre + size / 2)
    panel.add_patch(_rectangle(low[a], low[b], high[a] - low[a], high[b] - low[b]))
    if a == 0:  # 1U divisions along the long axis
        for x in np.linspace(low[0], high[0], 4)[1:-1]:
            panel.plot([x, x], [low[b], high[b]], color="0.6", linewidth=0.8, linestyle="--")


def _rectangle(x, y, w, h):
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), w, h, facecolor="#dfe8f3", edgecolor="#1f3b5c", linewidth=1.5, hatch="..",
                     label="body-mounted solar panels (all long faces)")


def _points(panel, data: xr.Dataset, a: int, b: int, labels: bool) -> None:
    colours = ("#d62728", "#2ca02c", "#9467bd")
    for index, mass in enumerate(data.mass.values):
        start, end = 1e3 * data.rail_start.sel(mass=mass).values, 1e3 * data.rail_end.sel(mass=mass).values
        home = 1e3 * data.home.sel(mass=mass).values
        panel.plot([start[a], end[a]], [start[b], end[b]], color=colours[index], linewidth=4, alpha=0.5,
                   solid_capstyle="butt", label=f"{mass} rail (travel)" if labels else None)
        panel.plot(home[a], home[b], "o", color=colours[index], markersize=6,
                   label=f"{mass} mass at home" if labels else None)
    com = 1e3 * data.host_com.values
    cop = 1e3 * data.centre_of_pressure.values
    panel.plot(com[a], com[b], "k+", markersize=12, markeredgewidth=2, label="host CoM = system CoM (home)" if labels else None)
    panel.plot(cop[a], cop[b], "x", color="#ff7f0e", markersize=10, markeredgewidth=2,
               label="centre of pressure (flow along −i)" if labels else None)


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(12.0, 7.2), layout="constrained")
    grid = figure.add_gridspec(2, 3)
    panels = [figure.add_subplot(grid[0, :2]), figure.add_subplot(grid[1, :2]), figure.add_subplot(grid[0, 2])]
    for panel, (a, b, title) in zip(panels, VIEWS):
        _box_outline(panel, data, a, b)
        _points(panel, data, a, b, labels=panel is panels[0])
        panel.set(xlabel=f"{AXES[a]} (mm)", ylabel=f"{AXES[b]} (mm)", title=title, aspect="equal")
        panel.grid(alpha=0.3)
        if a == 0:
            panel.annotate("flight direction →", xy=(0.98, 1.02), xycoords="axes fraction", ha="right", fontsize=8)
    inset = figure.add_subplot(grid[1, 2])
    cop = 1e3 * data.centre_of_pressure.values
    authority = 1e3 * float(data.control_authority.max())
    inset.add_patch(_authority_box(-authority, -authority, 2 * authority))
    inset.plot(0.0, 0.0, "k+", markersize=12, markeredgewidth=2, label="host CoM")
    inset.plot(cop[1], cop[2], "x", color="#ff7f0e", markersize=10, markeredgewidth=2, label="roll axis through CoP")
    inset.set(xlabel="j (pitch) (mm)", ylabel="k (yaw) (mm)", aspect="equal",
              title=f"(d) end view, CoM scale: ±{authority:.2f} mm authority", xlim=(-2.5, 2.5), ylim=(-2.5, 2.5))
    inset.grid(alpha=0.3)
    inset.legend(fontsize=7, loc="upper right")
    figure.legend(*panels[0].get_legend_handles_labels(), loc="outside lower center", ncols=5, fontsize=8)
    figure.suptitle("Fig. 8 as modelled: 3U Shift-Mass Sat, body axes B0 (origin at the host CoM)")
    figure.savefig(path, dpi=150)


def _authority_box(x, y, side):
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), side, side, facecolor="none", edgecolor="#2ca02c", linestyle="--",
                     label="system CoM reachable by the j, k masses")


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig8_cubesat_model.png`` and ``fig8_cubesat_model.nc`` into ``out_dir``."""
    return write_figure(out_dir, "fig8_cubesat_model", compute(quick), _plot)
