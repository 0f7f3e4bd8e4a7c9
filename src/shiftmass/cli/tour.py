"""``shiftmass tour``: a short demonstration of what is in the package (the main job of ``make run``).

Builds the paper's 10 cm spherical host (Table 1: ρ_S = 500 kg/m³, κ = 0.1, CoM leading the centre of the
sphere by 3 % of R) with three shifting masses of 3 % of the host mass each, moves them along prescribed
sinusoids while the host tumbles, and shows that the total angular momentum is conserved by the coupled
integration (paper Eq. 17).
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
    return 0
