"""Reaction wheels on the 3U CubeSat, their momentum managed by the shifting masses (docs/savings.md).

The engine builds one sample of the realistic profile at 300 km; it is flown twice with three pico-class
wheels holding the orbit frame and no magnetorquers: once with the masses biasing the CoM so the drag
unloads the wheels, once with the masses locked at home. Run from the repository root:

    .venv/bin/python examples/wheels/wheels_unloading.py [orbits]
"""

from __future__ import annotations

import sys

import numpy as np

from shiftmass.analyses import savings
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.wheels import with_locked_masses


def main(orbits: float = 10.0, altitude_km: float = 300.0) -> dict[str, float]:
    """Peak per-wheel momentum (fraction of capacity) with and without unloading by the masses."""
    document = savings.scenario_document("cubesat_3u", altitude_km, 1, orbits)
    document["outputs"]["interval_s"] = 60.0
    scenario = parse_scenario(document, source="wheels_unloading example")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd  # ½ ρ̂ Ĉ_D, the on-board estimate
    run = build_sample(scenario, 0, context)
    capacity = savings.CUBESAT_WHEELS.max_momentum
    peaks = {}
    for label, sample in (("masses unload the wheels", run), ("masses locked", with_locked_masses(run))):
        flown = savings.unloading_run(sample, "cubesat_3u", drag_scale)  # wheels + masses, no magnetorquers
        data = result_dataset(flown.plant, flown.simulate())
        peaks[label] = float(np.abs(data.wheel_momentum.values).max()) / capacity
        print(f"{label:>26}: peak wheel momentum {100 * peaks[label]:5.1f} % of {1e3 * capacity:g} mN·m·s, "
              f"largest travel {1e3 * np.abs(data.travel.values).max():4.1f} mm, magnetorquers unused: "
              f"{bool(np.all(data.dipole.values == 0.0))}")
    return peaks


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
