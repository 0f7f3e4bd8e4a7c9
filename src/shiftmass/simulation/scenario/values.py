"""Value types of scenario keys and the scenario error.

Each value type checks one value as read from TOML (raising :class:`Invalid` with what is allowed) and
resolves it to a plain Python value in the file's units; ``type_name`` and ``allowed()`` feed the
generated reference ``docs/scenario.md``. :class:`ScenarioError` reports :class:`Issue` objects, each
naming the key path, the offending value and the allowed range or choices.
"""

from __future__ import annotations

import datetime as _dt
import difflib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass

from shiftmass.models import validation
from shiftmass.models.environment.activity import ACTIVITY_PRESETS

AXIS_TOLERANCE = 1e-6
"""Largest |‖axis‖ − 1| accepted for a mass axis in a file; the axis is then normalised exactly."""


def show(value) -> str:
    """A value as it would be written in a scenario file (JSON/TOML-like), for messages."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    return json.dumps(value, ensure_ascii=False, default=str)


def suggestion(word: str, options) -> str:
    """`` (did you mean "x"?)`` when ``word`` is close to one of ``options``, else ``""``."""
    close = difflib.get_close_matches(str(word), [str(o) for o in options], n=1, cutoff=0.6)
    return f' (did you mean "{close[0]}"?)' if close else ""


@dataclass(frozen=True)
class Issue:
    """One problem of a scenario: the key path (``masses[1].travel_m``), the offending value as written
    (``None`` when the key is missing) and what is allowed."""

    path: str
    reason: str
    value: object = None
    has_value: bool = True

    def __str__(self) -> str:
        if self.has_value:
            return f"{self.path} = {show(self.value)}: {self.reason}"
        return f"{self.path}: {self.reason}"


class ScenarioError(ValueError):
    """A scenario that cannot be used; ``issues`` lists every problem found, each naming its key path."""

    def __init__(self, issues, source: str = "<string>"):
        self.issues = tuple(issues)
        self.source = source
        if len(self.issues) == 1:
            text = f"{source}: {self.issues[0]}"
        else:
            lines = "\n".join(f"  - {issue}" for issue in self.issues)
            text = f"{source}: {len(self.issues)} problems in the scenario:\n{lines}"
        super().__init__(text)


class Invalid(Exception):
    """Raised by a value type: ``reason`` says what is allowed; ``suffix``/``value`` point inside a table."""

    def __init__(self, reason: str, suffix: str = "", value=None, has_value: bool = False):
        super().__init__(reason)
        self.reason = reason
        self.suffix = suffix
        self.value = value
        self.has_value = has_value
        self.problems: tuple[Invalid, ...] = (self,)

    @classmethod
    def every(cls, problems: list[Invalid]) -> Invalid:
        """One exception reporting all ``problems`` of a table together (``problems`` non-empty)."""
        combined = cls(problems[0].reason, problems[0].suffix, problems[0].value, problems[0].has_value)
        combined.problems = tuple(problems)
        return combined


def _number_text(x: float) -> str:
    return "∞" if x == math.inf else "−∞" if x == -math.inf else f"{x:g}"


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# --------------------------------------------------------------------------------------------- value types
@dataclass(frozen=True)
class Number:
    """A finite real number in an interval (each end open or closed); resolved as float."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    @property
    def type_name(self) -> str:
        return "number"

    def allowed(self) -> str:
        if self.low == -math.inf and self.high == math.inf:
            return "any finite number"
        left = "(" if self.low_open or self.low == -math.inf else "["
        right = ")" if self.high_open or self.high == math.inf else "]"
        return f"{left}{_number_text(self.low)}, {_number_text(self.high)}{right}"

    def contains(self, x: float) -> bool:
        above = x > self.low if self.low_open else x >= self.low
        below = x < self.high if self.high_open else x <= self.high
        return above and below

    def check(self, value) -> float:
        if not _is_number(value):
            raise Invalid("expected a finite number" if self == Number() else f"expected a number in {self.allowed()}")
        x = float(value)
        if not math.isfinite(x):
            raise Invalid(f"must be finite; allowed {self.allowed()}")
        if not self.contains(x):
            raise Invalid(f"out of range; allowed {self.allowed()}")
        return x


POSITIVE = Number(0.0, math.inf, low_open=True)
FRACTION = Number(0.0, 1.0)


@dataclass(frozen=True)
class Integer:
    """A whole number in [low, high] (TOML integer; booleans and floats are rejected)."""

    low: int
    high: int = 2**63 - 1

    @property
    def type_name(self) -> str:
        return "integer"

    def allowed(self) -> str:
        return f"integer in [{self.low}, {self.high}]"

    def check(self, value) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise Invalid(f"expected an {self.allowed()}")
        if not self.low <= value <= self.high:
            raise Invalid(f"out of range; allowed {self.allowed()}")
        return int(value)


@dataclass(frozen=True)
class Flag:
    """A TOML boolean (``true`` / ``false``)."""

    @property
    def type_name(self) -> str:
        return "boolean"

    def allowed(self) -> str:
        return "true | false"

    def check(self, value) -> bool:
        if not isinstance(value, bool):
            raise Invalid("expected true or false")
        return value


@dataclass(frozen=True)
class Text:
    """A non-empty string (or any string when ``empty`` is allowed)."""

    empty: bool = False

    @property
    def type_name(self) -> str:
        return "string"

    def allowed(self) -> str:
        return "any string" if self.empty else "non-empty string"

    def check(self, value) -> str:
        if not isinstance(value, str):
            raise Invalid(f"expected a {self.allowed()}")
        if not self.empty and not value.strip():
            raise Invalid("must not be empty")
        return value


@dataclass(frozen=True)
class Name:
    """A name that is safe as a file name on every system: letters, digits, ``.``, ``_`` and ``-``, starting
    with a letter or digit, at most ``longest`` characters (campaign directories are named after it)."""

    longest: int = 100

    @property
    def type_name(self) -> str:
        return "string"

    def allowed(self) -> str:
        return f"1–{self.longest} characters A–Z a–z 0–9 . _ -, starting with a letter or digit"

    def check(self, value) -> str:
        import re

        if not isinstance(value, str):
            raise Invalid(f"expected a name: {self.allowed()}")
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", value) or len(value) > self.longest:
            raise Invalid(f"not a safe file name (it names the campaign directory); allowed {self.allowed()}")
        return value


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of names."""

    options: tuple[str, ...]

    @property
    def type_name(self) -> str:
        return "string"

    def allowed(self) -> str:
        return " | ".join(f'"{option}"' for option in self.options)

    def check(self, value) -> str:
        if not isinstance(value, str) or value not in self.options:
            hint = suggestion(value, self.options) if isinstance(value, str) else ""
            raise Invalid(f"choose one of {list(self.options)}{hint}")
        return value


@dataclass(frozen=True)
class Vector:
    """A list of ``length`` finite numbers, each in ``element``; resolved as a list of floats."""

    length: int = 3
    element: Number = Number()

    @property
    def type_name(self) -> str:
        return f"array of {self.length} numbers"

    def allowed(self) -> str:
        return "finite components" if self.element == Number() else f"components in {self.element.allowed()}"

    def check(self, value) -> list[float]:
        if not isinstance(value, list) or len(value) != self.length or not all(_is_number(v) for v in value):
            raise Invalid(f"expected {self.length} numbers")
        components = [float(v) for v in value]
        if not all(math.isfinite(v) and self.element.contains(v) for v in components):
            raise Invalid(f"{self.allowed()} required")
        return components


@dataclass(frozen=True)
class Axis:
    """A unit 3-vector (norm within ``AXIS_TOLERANCE``; normalised in the typed objects)."""

    @property
    def type_name(self) -> str:
        return "array of 3 numbers"

    def allowed(self) -> str:
        return f"unit vector (norm 1 ± {AXIS_TOLERANCE:g})"

    def check(self, value) -> list[float]:
        components = Vector().check(value)
        norm = math.sqrt(sum(c * c for c in components))
        if abs(norm - 1.0) > AXIS_TOLERANCE:
            raise Invalid(f"must be a unit vector (norm is {norm:.6g}; allowed 1 ± {AXIS_TOLERANCE:g})")
        return components


@dataclass(frozen=True)
class Interval:
    """``[low, high]`` with low ≤ 0 ≤ high (the travel of a mass around its home position)."""

    @property
    def type_name(self) -> str:
        return "array of 2 numbers"

    def allowed(self) -> str:
        return "[low, high] with low ≤ 0 ≤ high"

    def check(self, value) -> list[float]:
        if not isinstance(value, list) or len(value) != 2 or not all(_is_number(v) for v in value):
            raise Invalid("expected 2 numbers [low, high]")
        low, high = (float(v) for v in value)
        if not (math.isfinite(low) and math.isfinite(high)) or not low <= 0.0 <= high:
            raise Invalid("need finite low ≤ 0 ≤ high (the mass starts at its home position, s = 0)")
        return [low, high]


@dataclass(frozen=True)
class Inertia:
    """A 3×3 inertia tensor: symmetric, positive definite, triangle inequality (``validation.inertia_tensor``)."""

    @property
    def type_name(self) -> str:
        return "3×3 array of numbers"

    def allowed(self) -> str:
        return "symmetric, positive definite, principal moments obeying the triangle inequality"

    def check(self, value) -> list[list[float]]:
        rows_ok = isinstance(value, list) and len(value) == 3 and all(
            isinstance(row, list) and len(row) == 3 and all(_is_number(v) for v in row) for row in value)
        if not rows_ok:
            raise Invalid("expected a 3×3 array [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]")
        try:
            validation.inertia_tensor("inertia", value)
        except ValueError as exc:
            raise Invalid(f"not a physical inertia tensor ({str(exc).split(': ', 1)[-1]})") from None
        return [[float(v) for v in row] for row in value]


@dataclass(frozen=True)
class Epoch:
    """A UTC instant: an ISO 8601 string or a TOML date-time (offset converted to UTC); resolved as the
    canonical ISO string ``YYYY-MM-DDTHH:MM:SS[.ffffff]``."""

    low_year: int = 1961
    high_year: int = 2099

    @property
    def type_name(self) -> str:
        return "string or date-time"

    def allowed(self) -> str:
        return f"ISO 8601 UTC date-time, years {self.low_year}–{self.high_year}"

    def check(self, value) -> str:
        if isinstance(value, str):
            try:
                value = _dt.datetime.fromisoformat(value)
            except ValueError:
                raise Invalid(f"not an {self.allowed()} (e.g. \"2024-06-21T00:00:00\")") from None
        if isinstance(value, _dt.date) and not isinstance(value, _dt.datetime):
            value = _dt.datetime(value.year, value.month, value.day)
        if not isinstance(value, _dt.datetime):
            raise Invalid(f"expected an {self.allowed()}")
        if value.tzinfo is not None:
            value = value.astimezone(_dt.timezone.utc).replace(tzinfo=None)
        if not self.low_year <= value.year <= self.high_year:
            raise Invalid(f"out of range; allowed {self.allowed()}")
        return value.isoformat()


ACTIVITY_RANGES = {"f107": Number(0.0, 500.0), "f107a": Number(0.0, 500.0), "ap": Number(0.0, 400.0)}
"""Allowed solar flux (sfu) and geomagnetic (Ap) indices."""


@dataclass(frozen=True)
class Activity:
    """A preset name or a table ``{f107, f107a, ap}`` (sfu, sfu, Ap)."""

    @property
    def type_name(self) -> str:
        return "string or table"

    def allowed(self) -> str:
        presets = " | ".join(f'"{name}"' for name in ACTIVITY_PRESETS)
        ranges = ", ".join(f"{name} in {kind.allowed()}" for name, kind in ACTIVITY_RANGES.items())
        return f"{presets} or {{f107, f107a, ap}} with {ranges}"

    def check(self, value):
        if isinstance(value, str):
            return Choice(tuple(ACTIVITY_PRESETS)).check(value)
        if not isinstance(value, dict):
            raise Invalid(f"expected a preset {list(ACTIVITY_PRESETS)} or a table {{f107, f107a, ap}}")
        return check_table(value, ACTIVITY_RANGES, tuple(ACTIVITY_RANGES))


DISTRIBUTION_PARAMETERS = {"normal": ("mean", "std"), "uniform": ("low", "high"), "lognormal": ("median", "sigma")}


@dataclass(frozen=True)
class Distribution:
    """A dispersed quantity: a fixed number, ``{distribution = "normal", mean, std}`` (std > 0, mean in the
    physical range ``support``; draws are truncated to it), ``{distribution = "uniform", low, high}``
    (low < high, both in ``support``) or ``{distribution = "lognormal", median, sigma}`` (ln x normal with
    mean ln median and std sigma > 0, median > 0 in ``support``; a heavy upper tail, truncated to it)."""

    support: Number = Number()

    @property
    def type_name(self) -> str:
        return "number or table"

    def allowed(self) -> str:
        if self.support == Number():
            return "any finite values"
        return f"values in {self.support.allowed()}"

    def check(self, value):
        if _is_number(value):
            return self.support.check(value)
        if not isinstance(value, dict):
            raise Invalid('expected a number or a table {distribution = "normal", mean, std} | '
                          '{distribution = "uniform", low, high} | {distribution = "lognormal", median, sigma}')
        kind = value.get("distribution")
        if kind not in DISTRIBUTION_PARAMETERS:
            hint = suggestion(kind, DISTRIBUTION_PARAMETERS) if isinstance(kind, str) else ""
            raise Invalid(f"choose one of {list(DISTRIBUTION_PARAMETERS)}{hint}", ".distribution", kind,
                          has_value="distribution" in value)
        names = DISTRIBUTION_PARAMETERS[kind]
        parameters = {name: Number() for name in names}
        if kind == "uniform":
            parameters = {name: self.support for name in names}
        resolved, problems = table_problems({k: v for k, v in value.items() if k != "distribution"}, parameters,
                                            names)
        if kind == "normal":
            if "std" in resolved and resolved["std"] <= 0.0:
                problems.append(Invalid("must be > 0 (use a plain number for a fixed value)", ".std", value["std"],
                                        True))
            if "mean" in resolved and not self.support.contains(resolved["mean"]):
                problems.append(Invalid(f"the mean must lie in {self.support.allowed()}", ".mean", value["mean"],
                                        True))
        elif kind == "lognormal":
            if "sigma" in resolved and resolved["sigma"] <= 0.0:
                problems.append(Invalid("must be > 0 (use a plain number for a fixed value)", ".sigma",
                                        value["sigma"], True))
            if "median" in resolved and not (resolved["median"] > 0.0 and self.support.contains(resolved["median"])):
                problems.append(Invalid(f"the median must be > 0 and lie in {self.support.allowed()}", ".median",
                                        value["median"], True))
        elif {"low", "high"} <= resolved.keys() and not resolved["low"] < resolved["high"]:
            problems.append(Invalid("need low < high (use a plain number for a fixed value)", ".high",
                                    value["high"], True))
        if problems:
            raise Invalid.every(problems)
        return {"distribution": kind, **resolved}


@dataclass(frozen=True)
class DensityEstimate:
    """``"mean"`` (orbit-mean NRLMSISE-00 density at the altitude) or a density > 0 (kg/m³)."""

    @property
    def type_name(self) -> str:
        return "string or number"

    def allowed(self) -> str:
        return '"mean" or a number in (0, ∞)'

    def check(self, value):
        if value == "mean":
            return value
        if not _is_number(value):
            raise Invalid(f'expected {self.allowed()}')
        return POSITIVE.check(value)


def check_table(table: dict, kinds: Mapping[str, Number], required=()) -> dict:
    """Check a small inline table of numbers: unknown keys, missing keys, each value; every problem of the
    table is reported together (raises Invalid carrying them all)."""
    resolved, problems = table_problems(table, kinds, required)
    if problems:
        raise Invalid.every(problems)
    return resolved


def table_problems(table: dict, kinds: Mapping[str, Number], required=()) -> tuple[dict, list[Invalid]]:
    """The values of an inline table that are valid, and the problems of the others (see check_table)."""
    problems = [Invalid(f"unknown key{suggestion(name, list(kinds))}; allowed {list(kinds)}", f".{name}",
                        table[name], True) for name in table if name not in kinds]
    problems += [Invalid("missing (required)", f".{name}") for name in required if name not in table]
    resolved = {}
    for name, kind in kinds.items():
        if name in table:
            try:
                resolved[name] = kind.check(table[name])
            except Invalid as exc:
                problems.append(Invalid(exc.reason, f".{name}", table[name], True))
    return resolved, problems


COMPONENT_KEYS = {"kind", "name", "mass_kg", "density_kg_m3", "position_m", "orientation_deg", "size_m", "radius_m",
                  "length_m", "mesh_file", "mesh_unit"}
"""Keys of one ``[[host.components]]`` table (``models/mass_components.py``)."""


@dataclass(frozen=True)
class Components:
    """A list of host components (``[[host.components]]`` tables): kind box | cylinder | sphere | point | mesh,
    exactly one of mass_kg / density_kg_m3 (a point: mass_kg), position_m and orientation_deg (3-2-1 yaw,
    pitch, roll) and the kind's dimensions (size_m; radius_m, length_m; radius_m; mesh_file, mesh_unit)."""

    @property
    def type_name(self) -> str:
        return "array of tables"

    def allowed(self) -> str:
        return ("tables with kind = \"box\" | \"cylinder\" | \"sphere\" | \"point\" | \"mesh\", mass_kg or "
                "density_kg_m3, position_m, orientation_deg and the kind's dimensions")

    def check(self, value) -> list[dict]:
        if not isinstance(value, list) or not value or not all(isinstance(entry, dict) for entry in value):
            raise Invalid("expected one or more [[host.components]] tables")
        from shiftmass.models.mass_components import KINDS

        out = []
        for i, entry in enumerate(value):
            unknown = sorted(set(entry) - COMPONENT_KEYS)
            if unknown:
                raise Invalid(f"components[{i}] has unknown key(s) {unknown}; allowed {sorted(COMPONENT_KEYS)}")
            if entry.get("kind") not in KINDS:
                raise Invalid(f"components[{i}].kind = {entry.get('kind')!r}; choose one of {list(KINDS)}")
            for key in ("mass_kg", "density_kg_m3", "radius_m", "length_m"):
                if key in entry and not (_is_number(entry[key]) and entry[key] > 0):
                    raise Invalid(f"components[{i}].{key} = {entry[key]!r} must be a number > 0")
            for key in ("position_m", "orientation_deg", "size_m"):
                if key in entry and not (isinstance(entry[key], list) and len(entry[key]) == 3
                                         and all(_is_number(v) for v in entry[key])):
                    raise Invalid(f"components[{i}].{key} = {entry[key]!r} must be three numbers")
            out.append(dict(entry))
        return out
