"""Reaction-wheel plant benchmarks: the actuator-savings study's 4-orbit runs (``analyses/savings.py``: 300 km,
realistic profile, sample 0, tracks prepared), each of its four actuator sets on the sphere-with-wheels plant —
the runs the study flies 4 × 125 times for the sphere."""

from __future__ import annotations

import time

from shiftmass.analyses import savings
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario


def sphere_wheels_4orbit():
    """Best of 3 wall times (s) of the four 4-orbit runs of one savings-study sphere sample, after a warm-up."""
    scenario = parse_scenario(savings.scenario_document("sphere_25cm", 300.0, 1, 4.0), source="bench_wheels")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd
    flown = savings.configurations(build_sample(scenario, 0, context), "sphere_25cm", drag_scale).values()
    for run in flown:
        run.simulate()
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for run in flown:
            run.simulate()
        best = min(best, time.perf_counter() - start)
    return best, "s"


BENCHMARKS = {"savings.sphere_wheels_4orbit": sphere_wheels_4orbit}
