"""``shiftmass tour``: a short demonstration of what is in the package (the main job of ``make run``).

1. Dynamics: the paper's 10 cm spherical host (Table 1: ρ_S = 500 kg/m³, κ = 0.1, CoM leading the centre of
   the sphere by 3 % of R) with three shifting masses of 3 % of the host mass each, moved along prescribed
   sinusoids while the host tumbles: the coupled integration (paper Eq. 17) conserves the total angular
   momentum.
2. Closed loop: the same host with two masses (pitch, yaw) under quaternion feedback (Eqs. 43–46) in a
   300 km 10:30 sun-synchronous orbit (NRLMSISE-00, co-rotating atmosphere, truth C_D 10 % above the
   controller's), detumbling from a random attitude and 0.5 deg/s.

``--dt`` and ``--duration`` apply to both parts when given (defaults: 0.05 s and 4000 s for the dynamics,
1 s and 4 orbits for the closed loop). The step must divide the controller period (1 s); a result that is not
finite (the step too large for the dynamics) is reported as such, with exit code 2.
"""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    parser = subparsers.add_parser("tour", help="five-minute demonstration of the dynamics")
    parser.add_argument("--duration", type=float, help=f"simulated time of both parts (s, {MIN_DURATION_S:g} to "
                        f"{MAX_DURATION_S:g}; default {DYNAMICS_DURATION_S:g} s, and 4 orbits for the closed loop)")
    parser.add_argument("--dt", type=float, help=f"RK4 step of both parts (s, dividing 1 s, at least {MIN_DT_S:g}; "
                        f"default {DYNAMICS_DT_S:g} s, and 1 s for the closed loop)")
    parser.set_defaults(handler=_handle)


DYNAMICS_DURATION_S, DYNAMICS_DT_S = 4000.0, 0.05
MIN_DT_S, MIN_DURATION_S, MAX_DURATION_S = 1e-4, 600.0, 1.0e6
MAX_STEPS = 20_000_000
CONTROL_PERIOD_S = 1.0


def validate_options(duration: float | None, dt: float | None) -> None:
    """Refuse options the tour cannot honour (UserError naming the option and the allowed values)."""
    import math

    from shiftmass.cli.errors import UserError

    if duration is not None and not (math.isfinite(duration) and MIN_DURATION_S <= duration <= MAX_DURATION_S):
        raise UserError(f"--duration {duration:g}: allowed {MIN_DURATION_S:g} to {MAX_DURATION_S:g} s")
    if dt is not None:
        ratio = CONTROL_PERIOD_S / dt if math.isfinite(dt) and dt > 0 else math.nan
        if not (math.isfinite(dt) and MIN_DT_S <= dt <= CONTROL_PERIOD_S and abs(ratio - round(ratio)) <= 1e-9 * ratio):
            raise UserError(f"--dt {dt:g}: allowed a step in [{MIN_DT_S:g}, {CONTROL_PERIOD_S:g}] s that divides the "
                            f"controller period {CONTROL_PERIOD_S:g} s (e.g. 0.05, 0.1, 0.5, 1)")
    steps = (duration or DYNAMICS_DURATION_S) / (dt or DYNAMICS_DT_S)
    if steps > MAX_STEPS:
        raise UserError(f"--duration / --dt = {steps:.3g} steps: at most {MAX_STEPS:.0e} in the tour; use a larger "
                        "--dt or a shorter --duration")


def _not_finite(what: str) -> int:
    import sys

    print(f"shiftmass tour: error: {what} is not finite (the integration diverged): use a smaller --dt",
          file=sys.stderr)
    return 2


def _handle(args: argparse.Namespace) -> int:
    import time

    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from shiftmass.kernels.prescribed import propagate_sinusoidal, sinusoidal_initial_state
    from shiftmass.models.mass import MassSystem, ShiftingMass, SphereHost

    validate_options(args.duration, args.dt)
    duration = DYNAMICS_DURATION_S if args.duration is None else args.duration
    dt = DYNAMICS_DT_S if args.dt is None else args.dt
    console = Console()
    radius, kappa = 0.1, 0.1
    d_p = 0.03 * radius
    host = SphereHost(density=500.0, radius=radius, kappa=kappa, d_mp=d_p * (1 + kappa) / kappa)
    masses = [ShiftingMass(0.03 * host.mass, axis, s_min=-0.5 * radius, s_max=0.5 * radius, name=name)
              for axis, name in zip(np.eye(3), ("roll", "pitch", "yaw"))]
    system = MassSystem(host, masses)

    table = Table(title="Host and shifting masses (SI, body frame B0 at the host CoM)")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_row("host mass M0", f"{host.mass:.4f} kg")
    table.add_row("host inertia diag(I0)", "  ".join(f"{v:.3e}" for v in np.diag(host.inertia)) + " kg m²")
    table.add_row("d_p = d_c (CoM ahead of sphere centre)", f"{host.d_c * 1e3:.3f} mm")
    table.add_row("shifting masses", f"3 × {masses[0].mass:.4f} kg, travel ±{0.5 * radius * 1e3:.0f} mm")
    console.print(table)

    I0, M0, m, axis, home, In = system.kernel_arrays()
    amplitude = np.full(3, 0.4 * radius)
    frequency = 2 * np.pi / np.array([60.0, 85.0, 110.0])
    phase = np.array([0.0, 1.0, 2.0])
    y0 = sinusoidal_initial_state(np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.05, -0.04, 0.03]),
                                  amplitude, frequency, phase)
    steps = int(round(duration / dt))
    start = time.perf_counter()
    y, momentum = propagate_sinusoidal(y0, dt, steps, amplitude, frequency, phase, I0, M0, m, axis, home, In,
                                       max(1, steps // 100))
    elapsed = time.perf_counter() - start
    drift = np.linalg.norm(momentum - momentum[0], axis=1).max() / np.linalg.norm(momentum[0])
    host_change = np.linalg.norm(y[4:7] - y0[4:7]) / np.linalg.norm(y0[4:7])
    if not (np.isfinite(drift) and np.isfinite(host_change)):
        return _not_finite(f"the tumbling-host result with --dt {dt:g} s")
    console.print(f"Tumbling host, masses on sinusoids (periods 60/85/110 s): {steps:,} RK4 steps of {dt} s "
                  f"in {elapsed:.2f} s (including compilation on a first run).")
    console.print(f"Host rate changed by {100 * host_change:.1f} % while the total angular momentum about the "
                  f"system CoM drifted by {drift:.2e} (relative).")
    return _closed_loop(console, args.duration, args.dt)


TOUR_SCENARIO = {
    "scenario": {"name": "tour", "description": "detumbling a 10 cm sphere with two shifting masses"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [
        {"name": "pitch", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]},
        {"name": "yaw", "mass_fraction": 0.03, "axis": [0.0, 0.0, 1.0], "travel_over_radius": [-0.5, 0.5]},
    ],
    "orbit": {"altitude_km": 300.0, "duration_orbits": 4.0},
    "environment": {"wind": "corotation"},
    "aerodynamics": {"model": "fixed_cd"},
    "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0},
    "driver": {"rate_hz": 1.0},
    "integrator": {"dt_s": 1.0},
    "campaign": {"samples": 1, "seed": 1},
    "dispersions": {"cd": 2.42, "initial_attitude": "uniform_so3", "initial_rate_deg_s": 0.5},
}


def tour_scenario(duration: float | None, dt: float | None) -> dict:
    """The closed-loop scenario of the tour with the ``--duration`` / ``--dt`` given (None: its own)."""
    import copy

    settings = copy.deepcopy(TOUR_SCENARIO)
    if duration is not None:
        settings["orbit"] = {"altitude_km": settings["orbit"]["altitude_km"], "duration_s": duration}
    if dt is not None:
        settings["integrator"]["dt_s"] = dt
    return settings


def _closed_loop(console, duration: float | None, dt: float | None) -> int:
    import time

    import numpy as np

    from shiftmass.simulation.engine import build_sample
    from shiftmass.simulation.scenario import parse_scenario

    run = build_sample(parse_scenario(tour_scenario(duration, dt), source="shiftmass tour (--duration/--dt)"), 0)
    run.simulate()  # compile once
    start = time.perf_counter()
    result = run.simulate()
    elapsed = time.perf_counter() - start
    error = np.degrees(np.abs(result.rows[:, 0:3])).max(axis=1)
    travel = np.abs(result.rows[:, 6:8]).max()
    if not (np.all(np.isfinite(error)) and np.isfinite(travel)):
        return _not_finite("the closed-loop attitude error")
    unsettled = np.flatnonzero(error > 5.0)
    if not len(unsettled):
        settling = "below 5 deg from the start"
    elif unsettled[-1] + 1 < len(error):
        settling = f"below 5 deg after {result.times[unsettled[-1] + 1] / 3600:.1f} h"
    else:
        settling = "not yet below 5 deg at the end"
    span = "4 orbits" if duration is None else f"{duration:g} s"
    console.print(f"Closed loop, {span} at 300 km ({run.schedule.n_steps:,} RK4 steps of {run.schedule.dt:g} s "
                  f"in {elapsed * 1e3:.0f} ms): attitude error {error[0]:.0f} deg at start, {settling}, "
                  f"{error[-1]:.2f} deg at the end; masses travelled up to {1e3 * travel:.1f} mm.")
    command = shiftmass_command()
    example = example_path()
    console.print(f"Next: `{command} run {example} --out runs/quick` and `{command} summary runs/quick`.",
                  highlight=False, soft_wrap=True)
    return 0


def shiftmass_command() -> str:
    """How to call the CLI from the current folder: ``shiftmass`` when it is on PATH, else the path of the
    console script of this interpreter (e.g. ``.venv/bin/shiftmass``)."""
    import os
    import shutil
    import sys
    from pathlib import Path

    script = Path(sys.executable).parent / "shiftmass"
    found = shutil.which("shiftmass")
    if found and Path(found).resolve() == script.resolve():
        return "shiftmass"
    if not script.exists():
        return f"{sys.executable} -m shiftmass.cli.main"
    relative = os.path.relpath(script)
    return relative if not relative.startswith("..") else str(script)


def example_path() -> str:
    """``examples/quick_sphere.toml`` relative to the current folder (or absolute, from the checkout)."""
    import os
    from pathlib import Path

    checkout = Path(__file__).resolve().parents[3] / "examples" / "quick_sphere.toml"
    if not checkout.is_file():
        return "examples/quick_sphere.toml"
    relative = os.path.relpath(checkout)
    return relative if not relative.startswith("..") else str(checkout)
