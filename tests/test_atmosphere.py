"""NRLMSISE-00 through our wrapper: official 17 cases (independent pymsis evaluation and, where LST
consistency does not matter, the published values), units, time handling, no downloads, bad inputs."""

from __future__ import annotations

import csv
import datetime
import socket

import numpy as np
import pymsis
import pytest

from shiftmass.environment import atmosphere
from shiftmass.models.environment import atmosphere as atmosphere_module
from shiftmass.models.environment.activity import ACTIVITY_PRESETS, SolarActivity, solar_activity
from shiftmass.models.environment.atmosphere import SPECIES, atmosphere_si
from shiftmass.models.environment.time import day_of_year, julian_date, ut_seconds

YEAR = 2003  # any non-leap year: NRLMSISE-00 uses only the day of year
AMU_G = 1.66e-24  # the atomic mass unit (g) hard-coded in NRLMSISE-00's density sum
MASS_AMU = {"He": 4, "O": 16, "N2": 28, "O2": 32, "Ar": 40, "H": 1, "N": 14}
CSV_SPECIES = {"He": "He_cm3", "O": "O_cm3", "N2": "N2_cm3", "O2": "O2_cm3", "Ar": "Ar_cm3", "H": "H_cm3",
               "N": "N_cm3", "O_anomalous": "anomO_cm3"}


@pytest.fixture(scope="module")
def cases(shared_data):
    with open(shared_data / "nrlmsise00" / "nrlmsise00_gtd7_17cases_expected.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def _storm_ap(row) -> np.ndarray | None:
    text = row["ap_array_sw9_minus1"]
    return np.array([float(v) for v in text.split(";")]) if text else None


def _wrapper(row, ut_s: float | None = None):
    """Our wrapper at the case inputs; the time comes from Python datetime arithmetic."""
    seconds = float(row["ut_sec"]) if ut_s is None else ut_s
    when = datetime.datetime(YEAR, 1, 1) + datetime.timedelta(days=int(row["doy"]) - 1, seconds=seconds)
    storm = _storm_ap(row)
    ap = float(row["ap_daily"]) if storm is None else storm[0]
    return atmosphere(when, float(row["alt_km"]), float(row["glat_deg"]), float(row["glon_deg"]),
                      float(row["f107"]), float(row["f107a"]), ap, ap_history=None if storm is None else storm[1:])


def _independent(row, ut_s: float | None = None) -> np.ndarray:
    """pymsis called directly with hand-built inputs (numpy date arithmetic, 7-element ap array)."""
    seconds = float(row["ut_sec"]) if ut_s is None else ut_s
    date = (np.datetime64(f"{YEAR}-01-01T00:00:00", "ns") + np.timedelta64(int(row["doy"]) - 1, "D")
            + np.timedelta64(int(round(seconds * 1e9)), "ns"))
    storm = _storm_ap(row)
    aps = np.full((1, 7), float(row["ap_daily"])) if storm is None else storm[None, :]
    switches = {} if storm is None else {"geomagnetic_activity": -1}
    return pymsis.calculate(np.array([date]), [float(row["glon_deg"])], [float(row["glat_deg"])],
                            [float(row["alt_km"])], [float(row["f107"])], [float(row["f107a"])], aps,
                            version=0, **switches)[0].astype(float)


def test_official_cases_match_independent_evaluation(cases):
    """All 17 cases, LST consistently from UT and longitude on both sides: ρ, T and species to 1e-5."""
    worst = 0.0
    for row in cases:
        ours = _wrapper(row)
        reference = _independent(row)
        assert ours.mass_density == pytest.approx(reference[0], rel=1e-5, abs=0.0), row["case"]
        assert ours.temperature == pytest.approx(reference[10], rel=1e-5), row["case"]
        finite = np.isfinite(reference[1:10])
        np.testing.assert_allclose(ours.number_density[finite], reference[1:10][finite], rtol=1e-5, atol=0.0)
        worst = max(worst, abs(float(ours.mass_density) / reference[0] - 1.0))
    assert worst < 1e-5


# Cases whose published values do not depend on the UT/LST inconsistency: at the equator (case 5) and
# below 72.5 km (cases 11-15) the model's UT-dependent terms vanish, so evaluating at the UT that makes
# UT + lon/15 equal the published LST of 16 h (UT = 74400 s at lon -70) reproduces the published output.
PUBLISHED_TOLERANCE = {"5": 1e-5, "11": 1e-5, "12": 1e-5, "13": 1e-5, "14": 1e-5, "15": 5e-4}  # 15: He at 70 km


@pytest.mark.parametrize("case", sorted(PUBLISHED_TOLERANCE, key=int))
def test_published_values_where_lst_is_consistent(cases, case):
    row = next(r for r in cases if r["case"] == case)
    consistent_ut = (float(row["lst_h"]) - float(row["glon_deg"]) / 15.0) * 3600.0
    assert consistent_ut == 74400.0
    ours = _wrapper(row, ut_s=consistent_ut)
    tolerance = PUBLISHED_TOLERANCE[case]
    # pymsis returns the total density including anomalous O (gtd7d): the derived column
    assert float(ours.mass_density) == pytest.approx(float(row["rho_incl_anomO_kgm3_DERIVED"]), rel=tolerance)
    assert float(ours.temperature) == pytest.approx(float(row["Talt_K"]), rel=tolerance)
    for species, column in CSV_SPECIES.items():
        published = float(row[column]) * 1e6  # cm^-3 -> m^-3
        if published > 0.0:
            assert float(ours.species_density(species)) == pytest.approx(published, rel=tolerance), species


def test_density_includes_anomalous_oxygen(cases):
    """Case 3 (1000 km): ρ = Σ m_i n_i including anomalous O (gtd7d); gtd7's ρ excludes it (+23 % here)."""
    row = next(r for r in cases if r["case"] == "3")
    ours = _wrapper(row)
    n = {name: float(ours.species_density(name)) for name in SPECIES}
    without = sum(MASS_AMU[name] * n[name] for name in MASS_AMU) * AMU_G * 1e-3  # kg per m^3
    with_anomalous = without + 16 * n["O_anomalous"] * AMU_G * 1e-3
    assert float(ours.mass_density) == pytest.approx(with_anomalous, rel=1e-5)
    assert float(ours.mass_density) / without - 1.0 > 0.2
    # the published columns obey the same relation: rho_gtd7 excludes anomalous O, the derived one adds it
    anomalous = float(row["anomO_cm3"]) * 16 * AMU_G * 1e3
    assert float(row["rho_incl_anomO_kgm3_DERIVED"]) == pytest.approx(float(row["rho_gtd7_kgm3"]) + anomalous,
                                                                      rel=1e-5)


def test_degrees_not_radians():
    """glat/glon are degrees at the public edge; the SI path takes radians and rejects degrees."""
    t = "2003-06-21T08:03:20"
    degrees = atmosphere(t, 400.0, 60.0, -70.0, 150, 150, 4)
    mistaken = atmosphere(t, 400.0, np.radians(60.0), np.radians(-70.0), 150, 150, 4)
    assert abs(float(mistaken.mass_density) / float(degrees.mass_density) - 1.0) > 0.05
    si = atmosphere_si(np.datetime64(t), 400e3, np.radians(60.0), np.radians(-70.0), SolarActivity(150, 150, 4))
    assert float(si.mass_density) == float(degrees.mass_density)
    with pytest.raises(ValueError, match=r"lat_rad = 60.0: allowed range is \[-1.5708, 1.5708\] rad"):
        atmosphere_si(np.datetime64(t), 400e3, 60.0, -70.0, SolarActivity(150, 150, 4))
    with pytest.raises(ValueError, match=r"alt_km = 400000.0: allowed range is \[0, 1000\] km"):
        atmosphere(t, 400e3, 60.0, -70.0, 150, 150, 4)  # metres passed as km


def test_universal_time_moves_the_diurnal_bulge():
    """At 0° E, UT 14 h is local afternoon (density maximum), UT 2 h (12 h later) local night."""
    day = atmosphere("2003-03-21T14:00", 400.0, 0.0, 0.0, 150, 150, 4).mass_density
    night = atmosphere("2003-03-21T02:00", 400.0, 0.0, 0.0, 150, 150, 4).mass_density
    assert day / night > 1.5
    # the same local time reached through longitude instead of UT gives nearly the same density
    shifted = atmosphere("2003-03-21T02:00", 400.0, 0.0, 180.0, 150, 150, 4).mass_density
    assert shifted / day == pytest.approx(1.0, abs=0.1)


def test_day_of_year_moves_the_helium_winter_bulge():
    """Helium piles up over the winter pole: at 60° N it is far higher in December than in June (day + 182)."""
    june = atmosphere("2003-06-21T12:00", 400.0, 60.0, 0.0, 150, 150, 4).species_density("He")
    december = atmosphere("2003-12-20T12:00", 400.0, 60.0, 0.0, 150, 150, 4).species_density("He")
    assert day_of_year(np.datetime64("2003-12-20")) - day_of_year(np.datetime64("2003-06-21")) == 182
    assert december / june > 2.0


def test_time_helpers():
    assert day_of_year(np.datetime64("2024-12-31T23:59")) == 366
    assert day_of_year(np.datetime64("2023-12-31T23:59")) == 365
    assert day_of_year(np.datetime64("2023-01-01T00:00")) == 1
    assert ut_seconds(np.datetime64("2023-05-05T08:03:20.25")) == pytest.approx(29000.25)
    jd1, jd2 = julian_date(np.datetime64("2000-01-01T12:00:00"))
    assert jd1 + jd2 == 2451545.0


def test_network_is_never_used(monkeypatch):
    """The wrapper passes every index, so pymsis never looks up (or downloads) space-weather files."""

    def refuse(*args, **kwargs):
        raise OSError("network access attempted")

    monkeypatch.setattr(socket, "socket", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    state = atmosphere(np.datetime64("2031-07-01T00:00") + np.arange(3) * np.timedelta64(1, "h"), 300.0, 10.0,
                       20.0, 140, 140, 15)
    assert np.all(state.mass_density > 1e-12)
    si = atmosphere_si(np.datetime64("2031-07-01T00:00"), 300e3, 0.1, 0.2, solar_activity("high"),
                       model="nrlmsis2.1")
    assert float(si.mass_density) > 1e-12


def test_broadcasting_and_fields():
    times = np.datetime64("2024-06-21T00:00") + np.arange(2)[:, None] * np.timedelta64(6, "h")
    state = atmosphere(times, np.array([[250.0, 350.0, 450.0]]), 45.0, 10.0, 140, 140, 15)
    assert state.mass_density.shape == (2, 3)
    assert state.temperature.shape == (2, 3)
    assert state.number_density.shape == (2, 3, len(SPECIES))
    assert np.all(np.diff(state.mass_density, axis=1) < 0.0)  # density falls with altitude
    assert np.all(np.isnan(state.species_density("NO")))  # not modelled by NRLMSISE-00
    assert np.all((state.temperature > 500.0) & (state.temperature < 2000.0))


def test_nrlmsis21_is_selectable():
    direct = pymsis.calculate(np.array([np.datetime64("2024-06-21T06:00")]), [10.0], [45.0], [300.0], [140.0],
                              [140.0], np.full((1, 7), 15.0), version=2.1)[0]
    ours = atmosphere("2024-06-21T06:00", 300.0, 45.0, 10.0, 140, 140, 15, model="nrlmsis2.1")
    assert float(ours.mass_density) == pytest.approx(float(direct[0]), rel=1e-6)
    msis00 = atmosphere("2024-06-21T06:00", 300.0, 45.0, 10.0, 140, 140, 15)
    assert float(ours.mass_density) != float(msis00.mass_density)
    assert 0.5 < float(ours.mass_density) / float(msis00.mass_density) < 2.0


def test_activity_presets():
    assert ACTIVITY_PRESETS["low"] == SolarActivity(65, 65, 0)
    assert ACTIVITY_PRESETS["moderate"] == SolarActivity(140, 140, 15)
    assert ACTIVITY_PRESETS["high"] == SolarActivity(250, 250, 45)
    assert solar_activity({"f107": 100, "f107a": 90, "ap": 7}) == SolarActivity(100, 90, 7)
    densities = [float(atmosphere("2024-06-21", 400.0, 0.0, 0.0, a.f107, a.f107a, a.ap).mass_density)
                 for a in ACTIVITY_PRESETS.values()]
    assert densities[0] < densities[1] < densities[2]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"alt_km": -1.0}, r"alt_km = -1.0: allowed range is \[0, 1000\] km"),
        ({"alt_km": [300.0, 1200.0]}, r"alt_km\[1\] = 1200.0: allowed range is \[0, 1000\] km"),
        ({"glat_deg": 91.0}, r"glat_deg = 91.0: allowed range is \[-90, 90\] deg"),
        ({"glon_deg": np.nan}, r"glon_deg = nan: must be finite"),
        ({"time_utc": np.datetime64("NaT")}, r"time_utc = NaT: times must be finite"),
        ({"time_utc": 1.5e9}, r"time_utc = 1500000000.0: expected UTC date-times"),
        ({"f107": -1.0}, r"f107 = -1.0: must be >= 0 sfu"),
        ({"f107a": -5.0}, r"f107a = -5.0: must be >= 0 sfu"),
        ({"ap": -2.0}, r"ap = -2.0: must be >= 0"),
        ({"model": "jacchia"}, r"model = 'jacchia': unknown; choose one of \['nrlmsise00', 'nrlmsis2.1'\]"),
    ],
)
def test_bad_input_is_rejected_before_computing(monkeypatch, kwargs, message):
    def must_not_run(*args, **kw):
        raise AssertionError("the model ran on invalid input")

    monkeypatch.setattr(pymsis, "calculate", must_not_run)  # the wrapper imports pymsis on first use
    arguments = {"time_utc": "2024-06-21T00:00", "alt_km": 300.0, "glat_deg": 0.0, "glon_deg": 0.0,
                 "f107": 140.0, "f107a": 140.0, "ap": 15.0} | kwargs
    with pytest.raises(ValueError, match=message):
        atmosphere(**arguments)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("extreme", r"activity = 'extreme': unknown; choose one of \['low', 'moderate', 'high'\]"),
        ({"f107": 100, "ap": 3}, r"expected exactly the keys \['ap', 'f107', 'f107a'\]"),
        ({"f107": -1, "f107a": 100, "ap": 3}, r"f107 = -1.0: must be >= 0"),
        ({"f107": 100, "f107a": 100, "ap": -3}, r"ap = -3.0: must be >= 0"),
    ],
)
def test_bad_activity(spec, message):
    with pytest.raises(ValueError, match=message):
        solar_activity(spec)
