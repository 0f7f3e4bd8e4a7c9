"""Scenario files (TOML): typed, validated scenario objects, overrides and sweeps, builders to the models.

A scenario file is checked key by key against ``scenario.schema.SCHEMA`` (unknown keys, types, ranges,
defaults), then across keys here (travel inside the body, the step dividing the task periods, ...). Every
problem is reported as a ``ScenarioError`` naming the key path, the value and what is allowed; all
problems of a file are collected and reported together. The file's units (km, deg, h, Hz, days) are
converted once, here, into the SI fields of small frozen dataclasses under :class:`Scenario`.

``Scenario.to_dict()`` is the fully resolved scenario (defaults filled, file units) and round-trips
through :func:`parse_scenario`; ``scenario_hash`` identifies it. ``with_overrides`` applies key-path
overrides to the keys *as written in the file*, so derived defaults (e.g. ``driver.max_speed_m_s = R``)
follow an overridden radius; ``sweep_grid`` builds the Cartesian product of such overrides.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shiftmass.kernels.limits import MAX_MASSES
from shiftmass.models.aero.gas import SurfaceInteraction
from shiftmass.models.environment.activity import SolarActivity, solar_activity
from shiftmass.models.environment.constants import R_EARTH
from shiftmass.models.environment.orbit import (
    CircularOrbit,
    argument_of_latitude_rate,
    sun_synchronous_inclination,
    sun_synchronous_orbit,
)
from shiftmass.models.control.wheels import RPM
from shiftmass.models.environment.time import after
from shiftmass.models.mass import MassSystem

if TYPE_CHECKING:  # the aerodynamic bodies import the compiled Sentman kernels (numba): built on demand
    from shiftmass.models.aero.panels import PanelBody
    from shiftmass.models.aero.sphere import SphereBody
from shiftmass.simulation.profiles import apply_profile, profile_keys
from shiftmass.simulation.python_function import load_function
from shiftmass.simulation.scenario.schema import SECTIONS, read_document
from shiftmass.simulation.scenario.sections import (
    AdaptiveSpec,
    AerodynamicsSpec,
    BoxHostSpec,
    CampaignSpec,
    ControllerSpec,
    DispersionsSpec,
    DisturbancesSpec,
    DriverSpec,
    SensorsSpec,
    EnvironmentSpec,
    EstimateSpec,
    Fixed,
    HostSpec,
    IntegratorSpec,
    LogNormal,
    MassSpec,
    MeshHostSpec,
    Normal,
    OrbitSpec,
    OutputsSpec,
    LqrSpec,
    PythonControllerSpec,
    PidYawSpec,
    QuaternionFeedbackSpec,
    Scenario,
    SphereHostSpec,
    Uniform,
    WheelControllerSpec,
    WheelsSpec,
    distribution_from_file,
)
from shiftmass.simulation.scenario.values import (
    ACTIVITY_RANGES,
    FRACTION,
    POSITIVE,
    Issue,
    Number,
    ScenarioError,
    show,
)

__all__ = [
    "Scenario", "ScenarioError", "load_scenario", "parse_scenario", "scenario_hash", "with_overrides",
    "sweep_grid", "parse_override_value", "parse_sweep_values", "build_mass_system", "build_orbit",
    "build_activity", "build_aero_body", "build_surface_interaction", "estimated_density", "describe",
    "SphereHostSpec", "BoxHostSpec", "MeshHostSpec", "MassSpec", "OrbitSpec", "EnvironmentSpec", "AerodynamicsSpec",
    "EstimateSpec", "QuaternionFeedbackSpec", "AdaptiveSpec", "PidYawSpec", "LqrSpec", "PythonControllerSpec",
    "WheelControllerSpec", "WheelsSpec", "DriverSpec", "IntegratorSpec", "OutputsSpec",
    "CampaignSpec", "DispersionsSpec", "DisturbancesSpec", "SensorsSpec", "HostSpec", "ControllerSpec", "Fixed", "Uniform", "Normal",
]

PERIOD_TOLERANCE = 1e-9
"""Relative tolerance of "dt divides the task period" and "the output interval is a multiple of dt"."""

INSIDE_TOLERANCE = 1e-12
"""Relative slack (of the body size) when checking that mass positions stay inside the body."""

SECONDS_PER_DAY = 86_400.0

CROSS_KEY_RULES: tuple[str, ...] = (
    "`host.d_p_over_radius` within ±κ/(1+κ), `host.d_mp_m` within ±`radius_m`: the point mass stays inside "
    "the sphere.",
    "`host.com_offset_m` inside the box: |offset| ≤ `size_m`/2 per axis.",
    "`masses[i].name` unique.",
    "`masses[i].home_m` and every position home + s·axis, s in the travel range, inside the body: within "
    "`radius_m` of the sphere centre (at −d_p **i** in B0), or within the half-sizes of the box around its "
    "geometric centre (at −`com_offset_m`). The message gives the travel this home and axis allow.",
    "`dispersions.axis_misalignment_deg` only with at most 3 masses (its variate slots).",
    "`orbit.duration_*` ≥ max(`outputs.interval_s`, 3 × `environment.track_step_s`).",
    "`driver.rate_hz` ≥ `controller.rate_hz`; `driver.natural_frequency_hz` < `driver.rate_hz`/2 (Nyquist).",
    f"`integrator.dt_s` divides 1/`controller.rate_hz` and 1/`driver.rate_hz` (relative tolerance "
    f"{PERIOD_TOLERANCE:g}).",
    "`outputs.interval_s` is a multiple of `integrator.dt_s`.",
    "`[wheels]`, when given: `max_speed_rpm`, `max_torque_nm` and one of `inertia_kg_m2` / `capacity_nms`; a sphere "
    "or box host (not a mesh); `controller.kind` = \"wheels\", \"quaternion_feedback\" or \"lqr\" (the last two "
    "leave the wheels idle).",
    "`controller.kind = \"wheels\"` needs a `[wheels]` section; `unloading = \"magnetorquers\"` needs "
    "`controller.max_dipole_am2`; `unload_off_fraction` ≤ `unload_on_fraction`; with `integral = true`, "
    "`integral_time_factor` > 1/(2 `damping`) (Routh–Hurwitz).",
)
"""Checks across keys, done after the per-key checks of the schema (documented in docs/scenario.md)."""


# ------------------------------------------------------------------------------------------------- parsing
def load_scenario(path) -> Scenario:
    """Read and validate a TOML scenario file (raises ScenarioError, or FileNotFoundError)."""
    path = Path(path)
    text = read_scenario_text(path)
    try:
        mapping = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([Issue("<file>", f"not valid TOML ({exc})", has_value=False)], str(path)) from None
    return parse_scenario(mapping, source=str(path))


def read_scenario_text(path: Path) -> str:
    """The text of a scenario file (a leading UTF-8 byte-order mark is dropped); a missing file, a folder,
    an unreadable or a binary file raise an error naming the path and what to do."""
    if path.is_dir():
        raise ScenarioError([Issue("<file>", "is a directory; give a scenario file (TOML), e.g. "
                                   "examples/quick_sphere.toml", has_value=False)], str(path))
    if not path.exists():
        raise FileNotFoundError(f"scenario file {path} does not exist; give the path of a TOML scenario "
                                "(see examples/ and docs/scenario.md)")
    data = path.read_bytes()  # PermissionError and the like name the path (shown by the CLI)
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError([Issue("<file>", f"not a UTF-8 text file (byte 0x{data[exc.start]:02x} at offset "
                                   f"{exc.start}); a scenario is a TOML text file", has_value=False)],
                            str(path)) from None
    if "\x00" in text:
        raise ScenarioError([Issue("<file>", f"holds a NUL character (offset {text.index(chr(0))}): a binary "
                                   "file, not a TOML scenario", has_value=False)], str(path))
    return text


def parse_scenario(mapping: Mapping, source: str = "<string>") -> Scenario:
    """Validate a parsed TOML document (nested dicts/lists) and build the typed :class:`Scenario`."""
    merged = apply_profile(mapping)
    document, issues = read_document(merged)
    from_profile = profile_keys(mapping)
    skipped = {issue.path for issue in issues if issue.path in from_profile and issue.reason.startswith("only allowed")}
    if skipped:  # profile keys that do not apply to this scenario (e.g. dispersions.cd with Sentman truth)
        document, issues = read_document(apply_profile(mapping, skipped))
    if issues:
        raise ScenarioError(issues, source)
    checks = _Checks()
    scenario = checks.build(document, source, mapping)
    if checks.issues:
        raise ScenarioError(checks.issues, source)
    return scenario


def _compact_json(document, sort_keys: bool = False) -> str:
    return json.dumps(document, sort_keys=sort_keys, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def _plain(mapping):
    """A deep copy of a TOML-like mapping with date-times as ISO strings (JSON-ready)."""
    return json.loads(json.dumps(mapping, default=lambda value: value.isoformat()))


def _divides(period: float, dt: float) -> bool:
    ratio = period / dt
    return ratio >= 1.0 - PERIOD_TOLERANCE and abs(ratio - round(ratio)) <= PERIOD_TOLERANCE * ratio


class _Checks:
    """Cross-key checks and conversion to the typed sections; collects issues."""

    def __init__(self):
        self.issues: list[Issue] = []

    def add(self, path: str, reason: str, value) -> None:
        self.issues.append(Issue(path, reason, value))

    def build(self, doc: dict, source: str, given: Mapping) -> Scenario:
        host = self.host(doc["host"], source)
        body_known = not self.issues
        masses = tuple(self.mass(i, table, host, doc["host"], body_known) for i, table in enumerate(doc["masses"]))
        names = [table["name"] for table in doc["masses"]]
        for i, name in enumerate(names):
            if name in names[:i]:
                self.add(f"masses[{i}].name", f"duplicate name (also masses[{names.index(name)}].name); names must "
                         "be unique", name)
        if "axis_misalignment_deg" in doc["dispersions"] and len(masses) > 3:
            self.add("dispersions.axis_misalignment_deg", f"rail misalignment is drawn for up to 3 masses; this "
                     f"scenario has {len(masses)} (remove the key or the extra masses)",
                     doc["dispersions"]["axis_misalignment_deg"])
        controller = self.controller(doc["controller"], host, masses)
        wheels = self.wheels(doc["wheels"], "wheels" in given, host, controller)
        if "wheels" not in given:
            del doc["wheels"]  # no section, no wheels (and the resolved scenario, its hash, as without the section)
        driver = self.driver(doc["driver"], controller)
        integrator = self.integrator(doc["integrator"], controller, driver)
        outputs = OutputsSpec(doc["outputs"]["interval_s"])
        if not _divides(outputs.interval, integrator.dt):
            self.add("outputs.interval_s", f"must be a multiple of integrator.dt_s = {integrator.dt:g} s",
                     outputs.interval)
        environment = self.environment(doc["environment"])
        orbit = self.orbit(doc["orbit"], outputs, environment)
        return Scenario(
            name=doc["scenario"]["name"], description=doc["scenario"]["description"], host=host, masses=masses,
            orbit=orbit, environment=environment, aerodynamics=self.aerodynamics(doc["aerodynamics"]),
            estimate=self.estimate(doc["estimate"]), controller=controller, driver=driver, integrator=integrator,
            outputs=outputs, campaign=CampaignSpec(**doc["campaign"]),
            dispersions=self.dispersions(doc["dispersions"]), disturbances=self.disturbances(doc["disturbances"]),
            sensors=self.sensors(doc["sensors"]), wheels=wheels, source=source, resolved_json=_compact_json(doc),
            given=_plain(given))

    def host_mass(self, table: dict, source: str, com_key: str):
        """(mass, inertia rows, CoM or None) from mass_kg/inertia_kg_m2, or from ``[[host.components]]`` (then
        the CoM, in the frame of ``com_key``, comes from them and that key must stay at its default)."""
        if "components" not in table:
            missing = [key for key in ("mass_kg", "inertia_kg_m2") if key not in table]
            for key in missing:
                self.issues.append(Issue(f"host.{key}", "required for this host kind (or give [[host.components]])",
                                         has_value=False))
            if missing:
                return 1.0, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), None
            return table["mass_kg"], tuple(tuple(row) for row in table["inertia_kg_m2"]), None
        for key in ("mass_kg", "inertia_kg_m2"):
            if key in table:
                self.add(f"host.{key}", "give either this key or [[host.components]], not both", table[key])
        if any(c != 0.0 for c in table[com_key]):
            self.add(f"host.{com_key}", "the CoM comes from [[host.components]]; leave this key out", table[com_key])
        from shiftmass.models.aero.mesh import load_mesh
        from shiftmass.models.mass_components import Component, combine

        base = source_folder(source)
        parts = []
        for i, entry in enumerate(table["components"]):
            path = f"host.components[{i}]"
            try:
                mesh = None
                if entry["kind"] == "mesh":
                    if "mesh_file" not in entry:
                        raise ValueError("a mesh component needs mesh_file")
                    file = Path(entry["mesh_file"]).expanduser()
                    file = (file if file.is_absolute() else base / file).resolve()
                    entry["mesh_file"] = str(file)
                    mesh = load_mesh(file, entry.get("mesh_unit", "m"))
                parts.append(Component(entry["kind"], entry.get("name", ""), entry.get("mass_kg"),
                                       entry.get("density_kg_m3"), tuple(entry.get("position_m", (0.0, 0.0, 0.0))),
                                       tuple(entry.get("orientation_deg", (0.0, 0.0, 0.0))),
                                       tuple(entry["size_m"]) if "size_m" in entry else None, entry.get("radius_m"),
                                       entry.get("length_m"), mesh))
            except (OSError, ValueError) as exc:
                self.add(path, str(exc), entry)
        if len(parts) != len(table["components"]):
            return 1.0, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), None
        props = combine(parts)
        return props.mass, tuple(tuple(float(v) for v in row) for row in props.inertia), props.com

    def host(self, table: dict, source: str = "") -> HostSpec:
        if table["kind"] == "mesh":
            return self.mesh_host(table, source)
        if table["kind"] == "box":
            mass, inertia, com = self.host_mass(table, source, "com_offset_m")
            size = table["size_m"]
            offset = table["com_offset_m"] if com is None else [float(c) for c in com]
            if any(abs(c) > s / 2.0 for c, s in zip(offset, size)):
                self.add("host.com_offset_m", f"the CoM must lie inside the box: |offset| ≤ size_m/2 = "
                         f"{show([s / 2.0 for s in size])} m per axis", offset)
            return BoxHostSpec(mass, inertia, tuple(size), tuple(offset))
        radius, kappa = table["radius_m"], table["kappa"]
        limit = kappa / (1.0 + kappa)
        if "d_p_over_radius" in table:
            d_mp = table["d_p_over_radius"] * radius / limit
            if abs(d_mp) > radius * (1.0 + INSIDE_TOLERANCE):
                self.add("host.d_p_over_radius", f"allowed [{-limit:.6g}, {limit:.6g}] for kappa = {kappa:g} (the "
                         "point mass must stay inside the sphere, |d_MP| ≤ R)", table["d_p_over_radius"])
        else:
            d_mp = table["d_mp_m"]
            if abs(d_mp) > radius:
                self.add("host.d_mp_m", f"allowed [{-radius:g}, {radius:g}] m (inside the sphere, |d_MP| ≤ R)", d_mp)
        return SphereHostSpec(radius, table["density_kg_m3"], kappa, max(-radius, min(radius, d_mp)))

    def mesh_host(self, table: dict, source: str) -> HostSpec | None:
        """The mesh host: the file (relative to the scenario file, stored back as an absolute path so that a
        campaign's resolved copy finds it), checked and measured; its bounding box bounds the masses."""
        from shiftmass.models.aero.mesh import load_mesh

        base = source_folder(source)
        files = {}
        for key in ("mesh_file", "database_file"):
            if key in table:
                path = Path(table[key]).expanduser()
                path = (path if path.is_absolute() else base / path).resolve()
                table[key] = str(path)
                files[key] = path
        if "database_file" in files and not files["database_file"].is_file():
            self.add("host.database_file", "does not exist; build it with `shiftmass aero build MESH --out FILE` "
                     "or leave the key out", str(files["database_file"]))
        mass, inertia, com = self.host_mass(table, source, "com_m")
        com = np.array(table["com_m"] if com is None else com, dtype=float)
        try:
            mesh = load_mesh(files["mesh_file"], table["mesh_unit"])
        except (OSError, ValueError) as exc:
            self.add("host.mesh_file", str(exc), str(files["mesh_file"]))
            return MeshHostSpec(mass, inertia, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), str(files["mesh_file"]),
                                table["mesh_unit"], None, tuple(float(c) for c in com))
        lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
        if np.any(com < lo) or np.any(com > hi):
            self.add("host.com_m" if "components" not in table else "host.components",
                     f"the CoM must lie inside the mesh's bounding box {show(lo.round(6).tolist())} .. "
                     f"{show(hi.round(6).tolist())} m", com.tolist())
        return MeshHostSpec(mass, inertia, tuple(float(x) for x in hi - lo),
                            tuple(float(x) for x in com - 0.5 * (lo + hi)),
                            str(files["mesh_file"]), table["mesh_unit"],
                            str(files["database_file"]) if "database_file" in files else None,
                            tuple(float(x) for x in com))

    def mass(self, index: int, table: dict, host: HostSpec, host_table: dict, body_known: bool) -> MassSpec:
        """The typed mass; checks that it stays inside the body when the body itself is valid."""
        path = f"masses[{index}]"
        axis = np.array(table["axis"]) / np.linalg.norm(table["axis"])
        home = np.array(table["home_m"])
        if "travel_m" in table:
            travel_key, travel = "travel_m", table["travel_m"]
            s_min, s_max = travel
        else:
            travel_key, travel = "travel_over_radius", table["travel_over_radius"]
            s_min, s_max = (f * host_table["radius_m"] for f in travel)
        reach = _allowed_travel(host, home, axis) if body_known else (-math.inf, math.inf)
        if reach is None:
            self.add(f"{path}.home_m", f"outside the body ({_body_text(host)})", table["home_m"])
        elif s_min < reach[0] or s_max > reach[1]:
            scale = host_table.get("radius_m", 1.0) if travel_key == "travel_over_radius" else 1.0
            unit = " R" if travel_key == "travel_over_radius" else " m"
            self.add(f"{path}.{travel_key}", f"positions home + s·axis leave the body ({_body_text(host)}); allowed "
                     f"travel along this axis from this home: [{reach[0] / scale:.6g}, {reach[1] / scale:.6g}]{unit}",
                     travel)
        mass = table["mass_kg"] if "mass_kg" in table else table["mass_fraction"] * host.mass
        return MassSpec(table["name"], mass, tuple(float(c) for c in axis), tuple(float(c) for c in home),
                        float(s_min), float(s_max))

    def orbit(self, table: dict, outputs: OutputsSpec, environment: EnvironmentSpec) -> OrbitSpec:
        altitude = table["altitude_km"] * 1e3
        inclination = sun_synchronous_inclination(R_EARTH + altitude)
        period = 2.0 * math.pi / argument_of_latitude_rate(R_EARTH + altitude, inclination)
        key = "duration_s" if "duration_s" in table else "duration_orbits"
        duration = table[key] if key == "duration_s" else table[key] * period
        shortest = max(outputs.interval, 3.0 * environment.track_step)
        if duration < shortest:
            self.add(f"orbit.{key}", f"too short: the run must last at least {shortest:g} s (one output interval and "
                     f"three environment track steps); this is {duration:g} s", table[key])
        return OrbitSpec(altitude, table["ltan_h"], np.datetime64(table["epoch"], "ns"),
                         math.radians(table["argument_of_latitude_deg"]), period, duration)

    @staticmethod
    def environment(table: dict) -> EnvironmentSpec:
        return EnvironmentSpec(table["atmosphere"], solar_activity(table["activity"]), table["wind"],
                               table["track_step_s"])

    @staticmethod
    def aerodynamics(table: dict) -> AerodynamicsSpec:
        if table["model"] == "fixed_cd":
            return AerodynamicsSpec("fixed_cd", table["cd"], None)
        interaction = SurfaceInteraction(table["accommodation"], table["wall_temperature_k"], table["law"],
                                         table["mixture"])
        return AerodynamicsSpec("sentman", None, interaction)

    @staticmethod
    def estimate(table: dict) -> EstimateSpec:
        density = None if table["density"] == "mean" else table["density"]
        return EstimateSpec(table["cd"], density, table["flow"])

    def controller(self, table: dict, host: HostSpec, masses: tuple) -> ControllerSpec:
        kind = table["kind"]
        if kind == "lqr" and not isinstance(host, BoxHostSpec):
            self.add("controller.kind", "\"lqr\" (magnetorquers, panel aerodynamics) needs host.kind = \"box\" or \"mesh\"", kind)
        if kind == "pid_yaw" and isinstance(host, BoxHostSpec):
            self.add("controller.kind", "\"pid_yaw\" flies the 1-DOF yaw model of a spherical host (Eq. 35: yaw "
                     "only, the sphere's attitude-independent drag) and needs host.kind = \"sphere\"; a box or mesh "
                     "host, whose panel aerodynamics couple all three axes, flies with \"lqr\" or "
                     "\"quaternion_feedback\"", kind)
        if kind == "quaternion_feedback" and isinstance(host, BoxHostSpec) and table["roll_actuator"] == "ideal":
            self.add("controller.roll_actuator", "an ideal roll torquer exists on the sphere plant only; a box or "
                     "mesh host acts through its masses and magnetorquers: set roll_actuator = \"magnetorquers\" "
                     "(or \"none\", masses only)", "ideal")
        if kind != "pid_yaw" and len(masses) > MAX_MASSES:
            self.add("masses", f"{len(masses)} shifting masses: the steering of \"{kind}\" handles at most "
                     f"{MAX_MASSES}", len(masses))
        if (kind == "pid_yaw" and not isinstance(host, BoxHostSpec)
                and (len(masses) != 1 or not np.allclose(masses[0].axis, (0.0, 1.0, 0.0)))):
            self.add("controller.kind", "\"pid_yaw\" (1-DOF yaw model) needs exactly one mass with axis [0, 1, 0]",
                     kind)
        if kind == "lqr":
            if table["schedule_rate_off_deg_s"] <= table["schedule_rate_on_deg_s"]:
                self.add("controller.schedule_rate_off_deg_s", "must exceed controller.schedule_rate_on_deg_s = "
                         f"{table['schedule_rate_on_deg_s']:g} deg/s (hysteresis)", table["schedule_rate_off_deg_s"])
            return LqrSpec(table["rate_hz"], table["max_dipole_am2"], math.radians(table["schedule_rate_on_deg_s"]),
                           math.radians(table["schedule_rate_off_deg_s"]), math.radians(table["schedule_angle_on_deg"]),
                           table["integral_action"] == "integral_feedforward")
        if kind == "python":
            design = table["parameters_from"]
            if design == "lqr" and not isinstance(host, BoxHostSpec):
                self.add("controller.parameters_from", "\"lqr\" needs host.kind = \"box\" or \"mesh\"", design)
            try:
                load_function(table["function"])
            except ValueError as exc:
                self.add("controller.function", str(exc).split(": ", 1)[-1], table["function"])
            return PythonControllerSpec(table["rate_hz"], table["function"], design)
        if kind == "pid_yaw":
            crossover = table.get("bandwidth_factor", table.get("crossover_factor", 4.0))  # deprecated alias
            return PidYawSpec(table["rate_hz"], crossover, math.radians(table["phase_margin_deg"]),
                              table.get("closed_loop_bandwidth_factor"), table["anti_windup"])
        if kind == "adaptive":
            return self.adaptive(table, host)
        if kind == "wheels":
            return self.wheel_controller(table)
        return QuaternionFeedbackSpec(table["rate_hz"], table["bandwidth_factor"], table["damping"],
                                      table["roll_actuator"], table.get("max_roll_torque_nm"),
                                      table.get("magnetorquer_dipole_am2"))

    def adaptive(self, table: dict, host: HostSpec) -> AdaptiveSpec:
        low, high = table["rho_cd_range"]
        if not low <= 1.0 <= high:
            self.add("controller.rho_cd_range", "expected [low, high] with low ≤ 1 ≤ high: the bounds of the ρ C_D "
                     "estimate as factors on the mean-density estimate ρ̂ Ĉ_D, which it starts from", [low, high])
        radius = getattr(host, "radius", None)
        if radius is not None and table["max_cop_offset_m"] > radius:
            self.add("controller.max_cop_offset_m", f"must be ≤ host.radius_m = {radius:g} m (the centre of "
                     "pressure offset bound of the estimate)", table["max_cop_offset_m"])
        return AdaptiveSpec(table["rate_hz"], table["bandwidth_factor"], table["damping"], table["roll_actuator"],
                            table.get("max_roll_torque_nm"), table.get("magnetorquer_dipole_am2"),
                            table["adaptation_time_orbits"], (low, high), table["max_cop_offset_m"],
                            table["corotation"])

    def wheel_controller(self, table: dict) -> WheelControllerSpec:
        if table["unloading"] == "magnetorquers" and "max_dipole_am2" not in table:
            self.issues.append(Issue("controller.max_dipole_am2", "missing: unloading = \"magnetorquers\" needs the "
                                     "magnetorquers' dipole limit per rod (A·m²)", has_value=False))
        if table["unload_off_fraction"] > table["unload_on_fraction"]:
            self.add("controller.unload_off_fraction", "must be ≤ controller.unload_on_fraction = "
                     f"{table['unload_on_fraction']:g} (hysteresis)", table["unload_off_fraction"])
        if table["integral"] and table["integral_time_factor"] <= 0.5 / table["damping"]:
            self.add("controller.integral_time_factor", f"must exceed 1/(2 damping) = {0.5 / table['damping']:.6g}: "
                     "the linearised wheel loop with integral action is unstable below (Routh–Hurwitz); "
                     "10 leaves the Eq. (44) poles nearly unchanged", table["integral_time_factor"])
        return WheelControllerSpec(table["rate_hz"], table["bandwidth_rad_s"], table["damping"],
                                   table["integral_time_factor"] if table["integral"] else None,
                                   table["anti_windup"] == "conditional", table["unloading"],
                                   table.get("max_dipole_am2", 0.0), table["mass_gain_per_s"],
                                   table["magnetic_gain_per_s"], table["unload_on_fraction"],
                                   table["unload_off_fraction"])

    def wheels(self, table: dict, given: bool, host: HostSpec, controller: ControllerSpec) -> WheelsSpec | None:
        """The wheels of a given ``[wheels]`` section (None when absent), with the checks across sections."""
        if not given:
            if isinstance(controller, WheelControllerSpec):
                self.issues.append(Issue("controller.kind", "\"wheels\" needs a [wheels] section (max_speed_rpm, "
                                         "max_torque_nm and inertia_kg_m2 or capacity_nms)", "wheels"))
            return None
        missing = [key for key in ("max_speed_rpm", "max_torque_nm") if key not in table]
        if "inertia_kg_m2" not in table and "capacity_nms" not in table:
            missing.append("capacity_nms")
        for key in missing:
            hint = " (or inertia_kg_m2)" if key == "capacity_nms" else ""
            self.issues.append(Issue(f"wheels.{key}", f"missing (required when [wheels] is given){hint}",
                                     has_value=False))
        if isinstance(host, MeshHostSpec):
            self.issues.append(Issue("wheels", "reaction wheels fly on a sphere or box host; host.kind = \"mesh\" "
                                     "has no wheel plant: remove [wheels] or use a sphere or box host",
                                     has_value=False))
        if controller.kind not in ("wheels", "quaternion_feedback", "lqr"):
            self.issues.append(Issue("wheels", f"controller.kind = \"{controller.kind}\" cannot fly the wheel plant; "
                                     "use \"wheels\" (the wheels hold the attitude), or \"quaternion_feedback\" / "
                                     "\"lqr\" (wheels idle), or remove [wheels]", has_value=False))
        if missing:
            return None
        speed = table["max_speed_rpm"] * RPM
        inertia = table["inertia_kg_m2"] if "inertia_kg_m2" in table else table["capacity_nms"] / speed
        return WheelsSpec(inertia, speed, table["max_torque_nm"])

    def driver(self, table: dict, controller: ControllerSpec) -> DriverSpec:
        if table["rate_hz"] < controller.rate:
            self.add("driver.rate_hz", f"must be ≥ controller.rate_hz = {controller.rate:g} Hz", table["rate_hz"])
        if table["natural_frequency_hz"] >= table["rate_hz"] / 2.0:
            self.add("driver.natural_frequency_hz", f"must be < driver.rate_hz/2 = {table['rate_hz'] / 2.0:g} Hz "
                     "(Nyquist)", table["natural_frequency_hz"])
        return DriverSpec(table["kind"], table["rate_hz"], table["max_speed_m_s"], table["max_accel_m_s2"],
                          2.0 * math.pi * table["natural_frequency_hz"], table["damping"])

    def integrator(self, table: dict, controller: ControllerSpec, driver: DriverSpec) -> IntegratorSpec:
        dt = table["dt_s"]
        for task, spec in (("controller", controller), ("driver", driver)):
            if not _divides(spec.period, dt):
                self.add("integrator.dt_s", f"must divide the {task} period 1/{task}.rate_hz = {spec.period:g} s "
                         f"(relative tolerance {PERIOD_TOLERANCE:g})", dt)
        return IntegratorSpec(dt)

    @staticmethod
    def sensors(table: dict) -> SensorsSpec:
        arcsec = math.radians(1.0 / 3600.0)
        return SensorsSpec(table["attitude_noise_arcsec"] * arcsec, table["attitude_bias_arcsec"] * arcsec,
                           math.radians(table["rate_noise_deg_s"]), math.radians(table["rate_bias_deg_h"]) / 3600.0,
                           table["magnetometer_noise_nt"] * 1e-9, table["magnetometer_bias_nt"] * 1e-9,
                           table["travel_resolution_m"], table["driver_lag_s"])

    @staticmethod
    def disturbances(table: dict) -> DisturbancesSpec:
        return DisturbancesSpec(table["gravity_gradient"], tuple(table["residual_dipole_am2"]),
                                table["solar_pressure"], table["reflectivity"])

    @staticmethod
    def dispersions(table: dict) -> DispersionsSpec:
        def optional(name: str, support: Number, factor: float = 1.0):
            return distribution_from_file(table[name], support, factor) if name in table else None

        anywhere = Number()
        return DispersionsSpec(
            cd=optional("cd", POSITIVE), accommodation=optional("accommodation", FRACTION),
            epoch_offset=distribution_from_file(table["epoch_offset_days"], anywhere, SECONDS_PER_DAY),
            orbit_phase=optional("orbit_phase_deg", anywhere, math.pi / 180.0),
            f107=optional("f107", ACTIVITY_RANGES["f107"]), ap=optional("ap", ACTIVITY_RANGES["ap"]),
            initial_attitude=table["initial_attitude"],
            initial_rate=distribution_from_file(table["initial_rate_deg_s"], anywhere, math.pi / 180.0),
            density_scale=optional("density_scale", Number(0.0, 10.0, low_open=True)),
            alternative_atmosphere_fraction=table["alternative_atmosphere_fraction"],
            f107a=optional("f107a", ACTIVITY_RANGES["f107a"]),
            f107_ratio=optional("f107_ratio", Number(0.0, 5.0, low_open=True)),
            wind_scale=optional("wind_scale", Number(0.0, 10.0)), com_offset=optional("com_offset_m", anywhere),
            inertia_error=optional("inertia_error", Number(-0.5, 0.5)),
            axis_misalignment=optional("axis_misalignment_deg", Number(0.0, 10.0), math.pi / 180.0),
            residual_dipole=optional("residual_dipole_am2", anywhere))


def _body_text(host: HostSpec) -> str:
    if isinstance(host, SphereHostSpec):
        return f"sphere of radius {host.radius:g} m centred at {show(host.centre.round(12).tolist())} m in B0"
    if isinstance(host, MeshHostSpec):
        return (f"bounding box {show([round(s, 6) for s in host.size])} m of the mesh, centred at "
                f"{show((host.centre + 0.0).round(6).tolist())} m in B0")
    return f"box {show(list(host.size))} m centred at {show((host.centre + 0.0).tolist())} m in B0"


def _allowed_travel(host: HostSpec, home: np.ndarray, axis: np.ndarray) -> tuple[float, float] | None:
    """Interval of s keeping home + s·axis inside the body (m), or None when home itself is outside."""
    if isinstance(host, SphereHostSpec):
        slack = INSIDE_TOLERANCE * host.radius
        offset = home - host.centre
        b = float(axis @ offset)
        c = float(offset @ offset) - (host.radius + slack) ** 2
        if c > 0.0:
            return None
        root = math.sqrt(b * b - c)
        return -b - root, -b + root
    half = np.array(host.size) / 2.0 * (1.0 + INSIDE_TOLERANCE)
    offset = home - host.centre
    if np.any(np.abs(offset) > half):
        return None
    low, high = -math.inf, math.inf
    for k in range(3):
        if axis[k] != 0.0:
            ends = sorted(((-half[k] - offset[k]) / axis[k], (half[k] - offset[k]) / axis[k]))
            low, high = max(low, ends[0]), min(high, ends[1])
    return low, high


# ------------------------------------------------------------------------------------- identity and TOML
def scenario_hash(scenario: Scenario) -> str:
    """sha256 (hex) of the canonical JSON (sorted keys, compact) of the resolved scenario: the campaign identity."""
    canonical = _compact_json(scenario.to_dict(), sort_keys=True)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


# ------------------------------------------------------------------------------------- overrides, sweeps
_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def _set(document: dict, path: str, value) -> None:
    segments = path.split(".")
    matches = [_SEGMENT.match(segment) for segment in segments]
    if len(segments) < 2 or not all(matches) or matches[-1].group(2) is not None:
        raise ScenarioError([Issue(path, "not a key path (e.g. host.radius_m, masses[0].mass_fraction)",
                                   has_value=False)], "overrides")
    node = document
    for depth, match in enumerate(matches):
        name, index = match.group(1), match.group(2)
        last = depth == len(matches) - 1
        here = ".".join(segments[: depth + 1])
        if index is not None:
            entries = node.get(name)
            if not isinstance(entries, list) or int(index) >= len(entries):
                count = len(entries) if isinstance(entries, list) else 0
                raise ScenarioError([Issue(here, f"no such entry (the scenario has {count} [[{name}]] tables)",
                                           has_value=False)], "overrides")
            node = entries[int(index)]
            continue
        if last:
            section = SECTIONS.get(segments[0].split("[")[0]) if depth == 1 else None
            group = section.group_of(name) if section else None
            for other in group.keys if group else ():
                node.pop(other, None)
            node[name] = value
            return
        child = node.setdefault(name, {})
        if not isinstance(child, dict):
            raise ScenarioError([Issue(here, "is not a table; override the whole value instead", child)], "overrides")
        node = child


OVERRIDES_MARK = " [overrides: "


def source_folder(source: str | None) -> Path:
    """Folder that relative file names in a scenario (mesh, database) are taken from: the scenario file's own
    (also for a copy with overrides, whose source is ``FILE [overrides: …]``), else the working directory."""
    name = (source or "").split(OVERRIDES_MARK)[0]
    return Path(name).parent if name and Path(name).is_file() else Path.cwd()


def with_overrides(scenario: Scenario, overrides: Mapping[str, object]) -> Scenario:
    """The scenario with ``{"host.radius_m": 0.1, "masses[0].mass_fraction": 0.05, ...}`` applied to its keys
    as written in the file, validated again. Setting one key of a one-of group (``mass_kg`` /
    ``mass_fraction``, ``duration_orbits`` / ``duration_s``, ...) removes the other."""
    given = copy.deepcopy(dict(scenario.given))
    for path, value in overrides.items():
        _set(given, path, value)
    text = ", ".join(f"{path}={show(value)}" for path, value in overrides.items())
    return parse_scenario(given, source=f"{scenario.source}{OVERRIDES_MARK}{text}]" if text else scenario.source)


def sweep_grid(scenario: Scenario, grid: Mapping[str, Sequence]) -> list[tuple[dict, Scenario]]:
    """Design points of the Cartesian product of ``{"key.path": [v1, v2, ...], ...}`` (last key fastest),
    each as (overrides, Scenario). All points share the campaign seed: common random numbers."""
    for path, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
            raise ScenarioError([Issue(path, "expected a non-empty list of values to sweep", values)], "sweep")
    keys = list(grid)
    points = []
    for combination in itertools.product(*(grid[key] for key in keys)):
        overrides = dict(zip(keys, combination))
        points.append((overrides, with_overrides(scenario, overrides)))
    return points


def parse_override_value(text: str):
    """A CLI value in TOML syntax (``0.1``, ``4``, ``"hwm14"``, ``[0.1, 0.2]``, ``{distribution = "normal",
    mean = 2.2, std = 0.22}``, ``true``); a bare word that is not TOML (``low``, ``hwm14``) is a string."""
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.+-]*", text.strip()):
            return text.strip()
        raise ValueError(f"{text!r}: not a TOML value (numbers, \"strings\", [arrays], {{tables}}) "
                         "nor a bare word") from None


def parse_sweep_values(text: str) -> list:
    """``"0.1,0.25"`` → ``[0.1, 0.25]``: comma-separated values (commas inside brackets, braces or quotes do
    not split), each parsed by :func:`parse_override_value`."""
    parts, depth, quote, start = [], 0, False, 0
    for i, char in enumerate(text):
        if char == '"':
            quote = not quote
        elif not quote and char in "[{":
            depth += 1
        elif not quote and char in "]}":
            depth -= 1
        elif not quote and depth == 0 and char == ",":
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [parse_override_value(part.strip()) for part in parts]


# ---------------------------------------------------------------------------------------------- builders
def build_mass_system(scenario: Scenario) -> MassSystem:
    """Host model (SphereHost or RigidHost) with the ShiftingMass objects, SI, B0."""
    return MassSystem(scenario.host.model(), tuple(mass.model() for mass in scenario.masses))


def build_orbit(scenario: Scenario, epoch_offset_s: float = 0.0, argument_of_latitude: float | None = None
                ) -> CircularOrbit:
    """The SSO at epoch + ``epoch_offset_s`` (s; LTAN kept) with the spacecraft at ``argument_of_latitude``
    (rad; default the scenario's) at that epoch."""
    orbit = scenario.orbit
    epoch = np.atleast_1d(after(orbit.epoch, epoch_offset_s, "epoch_offset_s"))[0]
    u = orbit.argument_of_latitude if argument_of_latitude is None else argument_of_latitude
    return sun_synchronous_orbit(orbit.altitude, orbit.ltan_h, epoch, u)


def build_activity(scenario: Scenario, f107: float | None = None, f107a: float | None = None,
                   ap: float | None = None) -> SolarActivity:
    """The nominal activity with any of F10.7 (sfu), F10.7a (sfu), Ap replaced."""
    nominal = scenario.environment.activity
    return SolarActivity(nominal.f107 if f107 is None else f107, nominal.f107a if f107a is None else f107a,
                         nominal.ap if ap is None else ap)


def build_aero_body(scenario: Scenario) -> "SphereBody | PanelBody":
    """The host's aerodynamic body in B0: the sphere at its centre, or the box at its geometric centre."""
    from shiftmass.models.aero.panels import box
    from shiftmass.models.aero.sphere import SphereBody

    host = scenario.host
    if isinstance(host, SphereHostSpec):
        return SphereBody(host.radius, tuple(host.centre))
    return box(host.size, host.centre)


def build_surface_interaction(scenario: Scenario, accommodation: float | None = None) -> SurfaceInteraction:
    """The truth Sentman interaction, with the (dispersed) ``accommodation`` if given."""
    aero = scenario.aerodynamics
    if aero.interaction is None:
        raise ValueError(f"aerodynamics.model = {show(aero.model)}: no surface interaction (needs \"sentman\")")
    if accommodation is None:
        return aero.interaction
    base = aero.interaction
    return SurfaceInteraction(accommodation, base.wall_temperature, base.law, base.mixture)


def estimated_density(scenario: Scenario) -> float:
    """The controller's density ρ̂ (kg/m³): the fixed value, or the orbit-mean NRLMSISE-00 density of the
    nominal orbit (altitude, LTAN, epoch, nominal activity)."""
    if scenario.estimate.density is not None:
        return scenario.estimate.density
    from shiftmass.models.environment.track import mean_density

    orbit = scenario.orbit
    return mean_density(orbit.altitude, scenario.environment.activity, orbit.epoch, orbit.ltan_h, "nrlmsise00")


def describe(scenario: Scenario) -> str:
    """A short human-readable summary (the ``shiftmass check`` output)."""
    host = scenario.host
    if isinstance(host, SphereHostSpec):
        host_text = (f"sphere R = {host.radius:g} m, ρ = {host.density:g} kg/m³, κ = {host.kappa:g}, "
                     f"M = {host.mass:.4g} kg, d_p = {host.d_p * 1e3:.4g} mm (CoM leads the sphere centre)")
    elif isinstance(host, MeshHostSpec):
        host_text = f"mesh {host.mesh_file} ({host.mesh_unit}), M = {host.mass:g} kg, CoM {show(list(host.com))} m"
    else:
        host_text = f"box {' × '.join(f'{s:g}' for s in host.size)} m, M = {host.mass:g} kg"
    orbit, d = scenario.orbit, scenario.dispersions
    dispersed = [item.name for item in fields(d) if isinstance(getattr(d, item.name), (Normal, Uniform, LogNormal))]
    if d.alternative_atmosphere_fraction > 0.0:
        dispersed.append("atmosphere model")
    if d.initial_attitude == "uniform_so3":
        dispersed.append("initial_attitude")
    lines = [
        f"scenario   {scenario.name}  (hash {scenario_hash(scenario)[:12]})",
        f"host       {host_text}",
        *(f"mass       {m.name}: {m.mass:.4g} kg along {show(list(m.axis))}, travel [{m.s_min:.4g}, {m.s_max:.4g}] m"
          for m in scenario.masses),
        f"orbit      SSO {orbit.altitude / 1e3:g} km, LTAN {orbit.ltan_h:g} h, epoch {orbit.epoch}, "
        f"{orbit.duration:.6g} s ({orbit.duration / orbit.period:.4g} orbits)",
        f"truth      {scenario.environment.atmosphere}, wind {scenario.environment.wind}, "
        f"aerodynamics {scenario.aerodynamics.model}",
        f"control    {scenario.controller.kind} at {scenario.controller.rate:g} Hz, driver {scenario.driver.kind} "
        f"at {scenario.driver.rate:g} Hz, dt = {scenario.integrator.dt:g} s, outputs every "
        f"{scenario.outputs.interval:g} s",
        *([f"wheels     3 × {scenario.wheels.inertia * scenario.wheels.max_speed * 1e3:.4g} mN·m·s "
           f"({scenario.wheels.max_speed / RPM:.6g} rpm), {scenario.wheels.max_torque * 1e3:.4g} mN·m"]
          if scenario.wheels is not None else []),
        f"profile    {scenario.to_dict()['scenario'].get('profile', 'none')}; disturbances: "
        f"{', '.join(n for n, on in (('gravity gradient', scenario.disturbances.gravity_gradient), ('solar pressure', scenario.disturbances.solar_pressure), ('residual dipole', any(scenario.disturbances.residual_dipole) or d.residual_dipole is not None)) if on) or 'aerodynamics only'}; "
        f"sensors: {'perfect' if scenario.sensors.perfect else 'measured'}",
        f"campaign   {scenario.campaign.samples} samples, seed {scenario.campaign.seed}, "
        f"dispersed: {', '.join(dispersed) or 'nothing'}",
    ]
    return "\n".join(lines)
