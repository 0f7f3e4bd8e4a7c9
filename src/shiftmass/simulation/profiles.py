"""Named uncertainty profiles a scenario starts from (``[scenario] profile = "paper" | "realistic"``).

A profile is a partial scenario document: its keys fill in what the scenario file does not give (the
file's own keys always win, table by table), and a profile key that does not apply to the scenario (e.g.
``dispersions.cd`` with Sentman aerodynamics) is left out. Every entry carries its source; the table of
``docs/uncertainty.md`` and the files ``examples/profiles/*.toml`` are generated from :data:`PROFILES`
(``python -m shiftmass.simulation.profiles``; tests keep both equal to it).

* ``paper``: Table 1 of the paper as written (truth C_D normal 2.2 ± 0.22 around the controller's 2.2)
  in the paper's environment (10:30 LTAN SSO at the figures' June-solstice epoch, moderate activity,
  NRLMSISE-00 + HWM14), perfect knowledge of everything else, no other disturbance than aerodynamics.
* ``realistic``: the same design point flown through a year of epochs and a solar cycle of activity with
  the truth atmosphere off the controller's estimate, imperfect mass properties, disturbance torques and
  measured (not true) attitude, rate, field and mass position, with literature magnitudes.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping

NONE = "none"
"""Profile name of a scenario that starts from the schema defaults only."""


def _normal(mean, std):
    return {"distribution": "normal", "mean": mean, "std": std}


def _uniform(low, high):
    return {"distribution": "uniform", "low": low, "high": high}


def _lognormal(median, sigma):
    return {"distribution": "lognormal", "median": median, "sigma": sigma}


TABLE_1 = "Virgili-Llop, Polat & Romano, Table 1 (C_D 2.2, 10 % 1σ dispersion of the truth)"
PAPER_ENVIRONMENT = "the paper: moderate activity, 10:30 LTAN SSO; NRLMSISE-00 and HWM14 (Picone et al. 2002; Drob et al. 2015)"

PROFILES: dict[str, tuple[tuple[str, object, str], ...]] = {
    "paper": (
        ("environment.atmosphere", "nrlmsise00", PAPER_ENVIRONMENT),
        ("environment.activity", "moderate", PAPER_ENVIRONMENT + "; ECSS-E-ST-10-04C moderate: F10.7 = F10.7a = 140, Ap = 15"),
        ("environment.wind", "hwm14", PAPER_ENVIRONMENT),
        ("aerodynamics.model", "fixed_cd", TABLE_1),
        ("aerodynamics.cd", 2.2, TABLE_1),
        ("estimate.cd", 2.2, TABLE_1),
        ("dispersions.cd", _normal(2.2, 0.22), TABLE_1),
    ),
    "realistic": (
        ("environment.atmosphere", "nrlmsise00", PAPER_ENVIRONMENT + " (nominal truth and the controller's estimate)"),
        ("environment.activity", "moderate", "nominal level of the estimate (ECSS-E-ST-10-04C moderate)"),
        ("environment.wind", "hwm14", PAPER_ENVIRONMENT),
        ("aerodynamics.model", "fixed_cd", TABLE_1),
        ("aerodynamics.cd", 2.2, TABLE_1),
        ("estimate.cd", 2.2, TABLE_1),
        ("dispersions.cd", _normal(2.2, 0.22), TABLE_1 + "; Moe & Moe 2005 (Planet. Space Sci. 53): VLEO C_D ≈ 2.2 ± ~10 %"),
        ("dispersions.accommodation", _normal(0.9, 0.05), "Moe & Moe 2005: σ_a ≈ 0.85–1.0 below 300 km (with Sentman aerodynamics)"),
        ("dispersions.density_scale", _lognormal(1.0, 0.15), "NRLMSISE-00 density error ~15 % 1σ (Picone et al. 2002, JGR 107; "
         "Emmert 2015, Adv. Space Res. 56: model–data 10–20 %)"),
        ("dispersions.alternative_atmosphere_fraction", 0.5, "NRLMSIS 2.0/2.1 vs NRLMSISE-00 as structural model uncertainty "
         "(Emmert et al. 2021, Earth Space Sci. 8)"),
        ("dispersions.epoch_offset_days", _uniform(0.0, 365.25), "any day of the year: season and local-time geometry"),
        ("dispersions.orbit_phase_deg", _uniform(0.0, 360.0), "any start position along the orbit"),
        ("dispersions.f107a", _uniform(70.0, 220.0), "F10.7a over a solar cycle (NOAA SWPC, cycles 23–25: ~65–230 sfu)"),
        ("dispersions.f107_ratio", _normal(1.0, 0.1), "daily F10.7 about its 81-day mean: ~10 % 1σ (27-day rotational "
         "modulation; Tobiska et al. 2008, JASTP 70)"),
        ("dispersions.ap", _lognormal(7.0, 0.9), "daily Ap since 1932 (GFZ, Matzka et al. 2021, Space Weather 19): "
         "median ~7, heavy storm tail (P(Ap > 50) ≈ 1.5 %)"),
        ("dispersions.wind_scale", _normal(1.0, 0.5), "HWM14 thermospheric wind uncertainty ~±50 % (Drob et al. 2015, "
         "Earth Space Sci. 2; comparisons with GOCE/CHAMP winds)"),
        ("dispersions.com_offset_m", _normal(0.0, 5e-4), "CoM knowledge of a small spacecraft ~0.5 mm 1σ per axis "
         "(mass-properties measurement and integration tolerances)"),
        ("dispersions.inertia_error", _normal(0.0, 0.05), "CAD vs measured inertia ~5 % 1σ"),
        ("dispersions.axis_misalignment_deg", _uniform(0.0, 0.5), "rail mounting tolerance ≤ 0.5°"),
        ("dispersions.residual_dipole_am2", _normal(0.0, 5e-4), "magnetically clean nanosatellite residual dipole "
         "1e-4–1e-3 A·m² per axis (Inamori et al. 2011, Acta Astronaut. 69)"),
        ("disturbances.gravity_gradient", True, "always present"),
        ("disturbances.solar_pressure", True, "always present outside eclipse; C_R = 1.3 (typical surface mix)"),
        ("disturbances.reflectivity", 1.3, "C_R of mixed surfaces (Montenbruck & Gill 2000, §3.4)"),
        ("sensors.attitude_noise_arcsec", 10.0, "CubeSat-class star tracker, ~5–10″ cross-boresight 1σ (e.g. Blue Canyon "
         "NST, Sinclair ST-16)"),
        ("sensors.attitude_bias_arcsec", 20.0, "star-tracker-to-body alignment ~20″ 1σ"),
        ("sensors.rate_noise_deg_s", 0.0025, "MEMS gyro angle random walk 0.15°/√h ⇒ 0.0025°/s per 1 s sample "
         "(e.g. Sensonor STIM210 class)"),
        ("sensors.rate_bias_deg_h", 5.0, "MEMS gyro residual bias a few °/h after calibration"),
        ("sensors.magnetometer_noise_nt", 100.0, "AMR magnetometer noise ~100 nT (e.g. Honeywell HMC5983 class)"),
        ("sensors.magnetometer_bias_nt", 300.0, "magnetometer residual bias after on-orbit calibration ~300 nT"),
        ("sensors.travel_resolution_m", 1e-5, "lead-screw stepper: 10 µm per microstep"),
        ("sensors.driver_lag_s", 0.5, "stepper driver and motion-controller response ~0.5 s"),
    ),
}
"""Profile name → ((key path, value in the file's units, source), ...)."""


def profile_document(name: str) -> dict:
    """The partial scenario document of profile ``name`` (nested tables, file units)."""
    document: dict = {}
    for path, value, _ in PROFILES[name]:
        section, key = path.split(".", 1)
        document.setdefault(section, {})[key] = copy.deepcopy(value)
    return document


def apply_profile(mapping: Mapping, inapplicable=frozenset()) -> dict:
    """``mapping`` (a scenario document) on top of its ``scenario.profile``: every table of the profile filled
    in under the file's own keys. Profile keys listed in ``inapplicable`` ("section.key") are left out. An
    unknown or absent profile leaves the document as it is (the schema reports a bad name)."""
    document = copy.deepcopy(dict(mapping))
    scenario = document.get("scenario")
    name = scenario.get("profile", NONE) if isinstance(scenario, Mapping) else NONE
    if not isinstance(name, str) or name not in PROFILES:
        return document
    for section, table in profile_document(name).items():
        given = document.get(section, {})
        if not isinstance(given, Mapping):
            continue
        merged = {key: value for key, value in table.items() if f"{section}.{key}" not in inapplicable}
        merged.update(given)
        document[section] = merged
    return document


def profile_keys(mapping: Mapping) -> set[str]:
    """The "section.key" paths a document takes from its profile (not given in the file)."""
    scenario = mapping.get("scenario")
    name = scenario.get("profile", NONE) if isinstance(scenario, Mapping) else NONE
    if not isinstance(name, str) or name not in PROFILES:
        return set()
    keys = set()
    for path, _, _ in PROFILES[name]:
        section, key = path.split(".", 1)
        table = mapping.get(section, {})
        if not (isinstance(table, Mapping) and key in table):
            keys.add(path)
    return keys


def _show(value) -> str:
    if isinstance(value, dict):
        kind = value["distribution"]
        if kind == "normal":
            return f"normal({value['mean']:g}, {value['std']:g})"
        if kind == "uniform":
            return f"uniform({value['low']:g}, {value['high']:g})"
        return f"log-normal(median {value['median']:g}, σ_ln {value['sigma']:g})"
    if isinstance(value, bool):
        return "on" if value else "off"
    return f"{value:g}" if isinstance(value, float) else str(value)


def table_markdown() -> str:
    """The Markdown table of every profile quantity: key, paper value, realistic value, source."""
    paper = {path: value for path, value, _ in PROFILES["paper"]}
    lines = ["| key | `paper` | `realistic` | source of the realistic value |", "|---|---|---|---|"]
    for path, value, source in PROFILES["realistic"]:
        before = _show(paper[path]) if path in paper else "— (nominal / off)"
        lines.append(f"| `{path}` | {before} | {_show(value)} | {source} |")
    return "\n".join(lines) + "\n"


def profile_toml(name: str) -> str:
    """The profile as a TOML file (``examples/profiles/NAME.toml``)."""
    from shiftmass.simulation.scenario.sections import toml_value

    lines = [f"# Profile \"{name}\" (generated from src/shiftmass/simulation/profiles.py; do not edit by hand).",
             f"# A scenario starts from it with [scenario] profile = \"{name}\"; its own keys win.", ""]
    sources = {path: source for path, _, source in PROFILES[name]}
    for section, table in profile_document(name).items():
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f"{key} = {toml_value(value)}  # {sources[f'{section}.{key}']}")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover - documentation generator
    from pathlib import Path

    folder = Path("examples/profiles")
    folder.mkdir(parents=True, exist_ok=True)
    for profile in PROFILES:
        (folder / f"{profile}.toml").write_text(profile_toml(profile), encoding="utf-8")
    print(table_markdown(), end="")
