"""``shiftmass tour``: a short demonstration of what is in the package (the main job of ``make run``).

1. Dynamics: the paper's 10 cm spherical host (Table 1: ρ_S = 500 kg/m³, κ = 0.1, CoM leading the centre of
   the sphere by 3 % of R) with three shifting masses of 3 % of the host mass each, moved along prescribed
   sinusoids while the host tumbles: the coupled integration (paper Eq. 17) conserves the total angular
   momentum.
2. Closed loop: the same host with two masses (pitch, yaw) under quaternion feedback (Eqs. 43–46) in a
   300 km 10:30 sun-synchronous orbit (NRLMSISE-00, co-rotating atmosphere, truth C_D 10 % above the
   controller's), detumbling from a random attitude and 0.5 deg/s.
"""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    parser = subparsers.add_parser("tour", help="five-minute demonstration of the dynamics")
    parser.add_argument("--duration", type=float, default=4000.0, help="simulated time (s)")
    parser.add_argument("--dt", type=float, default=0.05, help="RK4 step (s)")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    import time

    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from shiftmass.kernels.prescribed import propagate_sinusoidal, sinusoidal_initial_state
    from shiftmass.models.mass import MassSystem, ShiftingMass, SphereHost
    from shiftmass.models.validation import positive

    duration = positive("--duration", args.duration, "s")
    dt = positive("--dt", args.dt, "s")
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
    console.print(f"Tumbling host, masses on sinusoids (periods 60/85/110 s): {steps:,} RK4 steps of {dt} s "
                  f"in {elapsed:.2f} s (including compilation on a first run).")
    console.print(f"Host rate changed by {100 * host_change:.1f} % while the total angular momentum about the "
                  f"system CoM drifted by {drift:.2e} (relative).")
    _closed_loop(console)
    return 0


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


def _closed_loop(console) -> None:
    import time

    import numpy as np

    from shiftmass.simulation.engine import build_sample
    from shiftmass.simulation.scenario import parse_scenario

    run = build_sample(parse_scenario(TOUR_SCENARIO, source="shiftmass tour"), 0)
    run.simulate()  # compile once
    start = time.perf_counter()
    result = run.simulate()
    elapsed = time.perf_counter() - start
    error = np.degrees(np.abs(result.rows[:, 0:3])).max(axis=1)
    unsettled = np.flatnonzero(error > 5.0)
    settled = result.times[unsettled[-1] + 1] if len(unsettled) and unsettled[-1] + 1 < len(error) else 0.0
    console.print(f"Closed loop, 4 orbits at 300 km ({run.schedule.n_steps:,} RK4 steps in {elapsed * 1e3:.0f} ms): "
                  f"attitude error {error[0]:.0f} deg at start, below 5 deg after {settled / 3600:.1f} h, "
                  f"{error[-1]:.2f} deg at the end; masses travelled up to "
                  f"{1e3 * np.abs(result.rows[:, 6:8]).max():.1f} mm.")
    console.print("Next: `shiftmass run examples/quick_sphere.toml --out runs/quick` and `shiftmass summary runs/quick`.")
