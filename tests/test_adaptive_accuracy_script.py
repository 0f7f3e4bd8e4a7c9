"""The adaptive law's accuracy script (examples/controllers/adaptive_accuracy.py, docs/controllers.md): its
``--without`` switches turn off what they name in both scenarios, and its per-orbit and travel-limit figures
are right on data whose answers are known."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from shiftmass.simulation.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("adaptive_accuracy",
                                                  ROOT / "examples" / "controllers" / "adaptive_accuracy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_without_switches_off_each_named_source_in_both_scenarios(script):
    adaptive, feedback = script.documents(450.0, 2.0, "sensors, com_offset,wind,density_error,solar_pressure")
    for document in (adaptive, feedback):
        scenario = parse_scenario(document)
        assert scenario.sensors.perfect and scenario.sensors.driver_lag == 0.0
        assert scenario.environment.wind == "corotation"
        assert document["dispersions"]["com_offset_m"] == 0.0
        assert document["dispersions"]["density_scale"] == 1.0
        assert document["disturbances"]["solar_pressure"] is False
    assert adaptive["controller"]["kind"] == "adaptive" and feedback["controller"]["kind"] == "quaternion_feedback"
    untouched, _ = script.documents(450.0, 2.0, None)
    assert not parse_scenario(untouched).sensors.perfect  # the realistic profile's sensors and driver lag
    assert parse_scenario(untouched).sensors.driver_lag > 0.0
    assert parse_scenario(untouched).environment.wind == "hwm14"


def test_one_sensor_key_can_be_switched_off_alone(script):
    adaptive, feedback = script.documents(400.0, 2.0, "rate_noise_deg_s")
    for document in (adaptive, feedback):
        sensors = parse_scenario(document).sensors
        assert sensors.rate_noise == 0.0
        assert sensors.rate_bias > 0.0 and sensors.attitude_noise > 0.0  # the others as the profile has them


def test_an_unknown_source_is_refused_with_the_choices(script):
    with pytest.raises(SystemExit, match="--without gyro: expected one or more of .*com_offset"):
        script.documents(450.0, 2.0, "wind,gyro")


def test_per_orbit_ratios_and_the_time_at_a_travel_limit(script):
    period = 100.0
    time = np.arange(0.0, 251.0, 10.0)  # 2.5 orbits: the last (partial) orbit runs to the last row
    truth = 1.0 + 0.5 * np.sin(time)
    scale = np.where(time < period, 2.0, np.where(time < 2 * period, 0.5, 1.0))
    data = SimpleNamespace(time=SimpleNamespace(values=time), rho_cd_estimate=SimpleNamespace(values=scale * truth),
                           rho_cd_truth=SimpleNamespace(values=truth))
    assert np.allclose(script.per_orbit(data, period), [2.0, 0.5, 1.0], rtol=1e-12)
    masses = [SimpleNamespace(s_min=-0.1, s_max=0.1), SimpleNamespace(s_min=-0.2, s_max=0.3)]
    travel = np.array([[0.0, 0.0], [0.0995, 0.0], [0.0, -0.1955], [0.09, 0.29], [-0.1, 0.3]])
    # row 1: 0.5 mm from +0.1 (margin 2 mm); row 2: 4.5 mm from −0.2 (margin 5 mm); row 3: 10 mm from both
    # limits (margins 2 and 5 mm); row 4: at both limits
    data = SimpleNamespace(travel=SimpleNamespace(values=travel))
    assert script.at_travel_limit(data, SimpleNamespace(masses=masses)) == pytest.approx(3 / 5, abs=0)
