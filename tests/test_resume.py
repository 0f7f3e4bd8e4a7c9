"""A run that goes on from a shorter run of the same sample (``closed_loop.simulate(resume=…)``, used by Fig. 7
to lengthen the unsettled runs): on the same tracks, the same bits as running the whole schedule at once —
state, held command and input, controller, driver and sensor states and the output rows all carry over."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from shiftmass.analyses.fig7_stabilisation import scenario_document
from shiftmass.simulation.closed_loop import Schedule, simulate
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario


def _sample(orbits: float, index: int = 3, profile: str = "realistic"):
    document = scenario_document(400.0, 4, orbits, profile)
    document["outputs"] = {"interval_s": 70.0}  # the shorter run does not end on an output step
    scenario = parse_scenario(document, source="test_resume")
    return scenario, build_sample(scenario, index, prepare(scenario))


def _shorter(run, duration: float):
    schedule = dataclasses.replace(run.schedule, duration=duration)
    return simulate(run.plant, run.controller, run.driver, run.truth, run.navigation, run.initial_state, schedule,
                    sensors=run.sensors)


@pytest.mark.parametrize("profile", ["realistic", "paper"])
def test_going_on_from_a_shorter_run_gives_the_bits_of_the_whole_run(profile):
    scenario, run = _sample(0.5, profile=profile)
    whole = run.simulate()
    half = _shorter(run, 0.23 * scenario.orbit.duration / 0.5)
    assert half.rows.shape[0] < whole.rows.shape[0] and half.carry[0] < run.schedule.n_steps
    assert not np.array_equal(half.final_state, whole.final_state)
    _, again = _sample(0.5, profile=profile)  # the sample built afresh: nothing shared with the first run
    resumed = again.simulate(resume=half)
    np.testing.assert_array_equal(resumed.rows, whole.rows)
    np.testing.assert_array_equal(resumed.final_state, whole.final_state)
    np.testing.assert_array_equal(resumed.controller_state, whole.controller_state)
    assert resumed.carry[0] == whole.carry[0] == run.schedule.n_steps
    for mine, theirs in zip(resumed.carry[1:], whole.carry[1:]):
        np.testing.assert_array_equal(mine, theirs)


def test_only_a_normal_end_of_the_same_plant_can_be_continued():
    scenario, run = _sample(0.5)
    half = _shorter(run, 600.0)
    with pytest.raises(ValueError, match="only a run that ended normally"):
        run.simulate(resume=dataclasses.replace(half, status=1))
    document = scenario_document(400.0, 4, 0.5, "realistic")
    document["masses"] = document["masses"][:1]
    other = parse_scenario(document, source="test_resume")
    with pytest.raises(ValueError, match="cannot be continued"):
        build_sample(other, 3, prepare(other)).simulate(resume=half)
