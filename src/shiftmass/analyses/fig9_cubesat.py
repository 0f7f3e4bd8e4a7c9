"""Fig. 9: the 3U "Shift-Mass Sat" detumbling and holding the orbit frame — Euler angles (a) and shifting-mass
positions (b) of one simulation (paper, "Practical implementation on a 3U CubeSat").

Conditions (the paper's where it gives them): 300 km 10:30 LTAN sun-synchronous orbit, initial angular
velocity 0.01 rad/s about each body axis relative to the orbit frame, body initially aligned with the orbit
frame, gain-scheduled LQR with three 150 g masses (70 mm travel) and 0.2 A·m² magnetorquers. Truth:
NRLMSISE-00 (moderate activity), co-rotation + HWM14 winds, Sentman panels (σ_a = 0.9). The vehicle is the
one of ``simulation/cubesat.py`` (host budget, CoM slightly off the roll axis, hence the steady mass bias).
4 orbits (quick: 1), outputs every 30 s.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import EPOCH, LTAN_H, write_figure
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.cubesat import (CUBESAT_3U_SIZE, COM_OFFSET, HOST_MASS, MAX_DIPOLE, SHIFTING_MASS, TRAVEL,
                                          shift_mass_sat_system)
from shiftmass.simulation.dispersions import draw_sample
from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.scenario import parse_scenario

INITIAL_RATE = (0.01, 0.01, 0.01)
"""rad/s about roll, pitch, yaw, relative to the orbit frame (paper)."""


def scenario_document(orbits: float, wind: str = "hwm14") -> dict:
    """The Shift-Mass Sat scenario, built from the vehicle model of ``simulation/cubesat.py``."""
    system = shift_mass_sat_system()
    host = system.host
    return {
        "scenario": {"name": "fig9_cubesat", "description": "Shift-Mass Sat, paper Fig. 9"},
        "host": {"kind": "box", "mass_kg": host.mass, "inertia_kg_m2": host.inertia.tolist(),
                 "size_m": list(CUBESAT_3U_SIZE), "com_offset_m": list(COM_OFFSET)},
        "masses": [{"name": m.name, "mass_kg": m.mass, "axis": m.axis.tolist(), "home_m": m.home.tolist(),
                    "travel_m": [m.s_min, m.s_max]} for m in system.masses],
        "orbit": {"altitude_km": 300.0, "ltan_h": LTAN_H, "epoch": str(EPOCH)[:19], "duration_orbits": orbits},
        "environment": {"activity": "moderate", "wind": wind},
        "aerodynamics": {"model": "sentman", "accommodation": 0.9},
        "controller": {"kind": "lqr", "rate_hz": 1.0, "max_dipole_am2": MAX_DIPOLE},
        "driver": {"rate_hz": 1.0, "max_speed_m_s": 0.002, "max_accel_m_s2": 0.0002, "natural_frequency_hz": 0.05},
        "integrator": {"dt_s": 1.0},
        "outputs": {"interval_s": 30.0},
        "campaign": {"samples": 1},
    }


def compute(quick: bool = False) -> xr.Dataset:
    """One closed-loop run from the paper's initial condition."""
    scenario = parse_scenario(scenario_document(1.0 if quick else 4.0), source="fig9_cubesat")
    draw = dataclasses.replace(draw_sample(scenario, 0), q_OB=(1.0, 0.0, 0.0, 0.0), initial_rate_rad_s=INITIAL_RATE)
    run = build_sample(scenario, 0, draw=draw)
    data = result_dataset(run.plant, run.simulate())
    data.attrs.update({"title": "Fig. 9: Shift-Mass Sat, Euler angles and shifting-mass positions",
                       "initial_rate_rad_s": np.array(INITIAL_RATE), "altitude_km": 300.0,
                       "scenario_toml": scenario.to_toml(),
                       "caption": (
                           "What was run: one closed-loop run of the 3U Shift-Mass Sat (box 0.34 × 0.1 × 0.1 m, three "
                           f"{1e3 * SHIFTING_MASS:.0f} g masses with ±{1e3 * TRAVEL:.0f} mm travel, "
                           f"{MAX_DIPOLE:g} A·m² magnetorquers, gain-scheduled LQR at 1 Hz) at 300 km, 10:30 LTAN SSO, "
                           f"{'1 orbit' if quick else '4 orbits'}, from the orbit-frame attitude with 0.01 rad/s about "
                           "each axis; truth NRLMSISE-00 (moderate), co-rotation + HWM14, Sentman panels σ_a = 0.9.\n"
                           f"Chosen to match the paper (it gives neither): host mass {HOST_MASS} kg so that one mass "
                           "from mid-travel to an end moves the CoM by the paper's 1.82 mm, and a host CoM offset "
                           f"of ({1e3 * COM_OFFSET[1]:+.1f}, {1e3 * COM_OFFSET[2]:+.1f}) mm off the roll axis, which "
                           "produces the steady mass bias the paper describes (docstring of simulation/cubesat.py).")})
    return data


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(9.0, 6.5), layout="constrained")
    euler_axes, mass_axes = figure.subplots(2, 1, sharex=True)
    hours = data.time.values / 3600.0
    for axis in data.axis.values:
        euler_axes.plot(hours, np.degrees(data.euler.sel(axis=axis)), label=axis)
    euler_axes.set(ylabel="Euler angle vs orbit frame (deg)", title="(a) Euler angles (3-2-1)")
    for mass in data.mass.values:
        mass_axes.plot(hours, 1e3 * data.travel.sel(mass=mass), label=f"{mass} mass")
    mass_axes.set(xlabel="time (h)", ylabel="mass travel from home (mm)", title="(b) shifting-mass positions")
    for panel in (euler_axes, mass_axes):
        panel.grid(alpha=0.3)
        panel.legend()
    figure.suptitle("Shift-Mass Sat at 300 km: detumbling from 0.01 rad/s per axis, gain-scheduled LQR")
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig9_cubesat.png`` and the plotted data ``fig9_cubesat.nc`` into ``out_dir``."""
    return write_figure(out_dir, "fig9_cubesat", compute(quick), _plot)
