"""Generate the scenario-file reference ``docs/scenario.md`` from the schema.

``python -m shiftmass.simulation.scenario.docs > docs/scenario.md``; a test checks that the committed file
equals :func:`render`, so the reference and the code never drift apart.
"""

from __future__ import annotations

from shiftmass.simulation.dispersions import DRAW_ORDER, DRAW_SLOTS
from shiftmass.simulation.scenario import CROSS_KEY_RULES
from shiftmass.simulation.scenario.schema import REQUIRED, SCHEMA, UNSET, Derived, Key, Section
from shiftmass.simulation.scenario.sections import toml_value
from shiftmass.simulation.scenario.values import AXIS_TOLERANCE, DISTRIBUTION_PARAMETERS

INTRODUCTION = f"""\
# Scenario file reference

<!-- Generated from src/shiftmass/simulation/scenario/schema.py by
     `python -m shiftmass.simulation.scenario.docs > docs/scenario.md`; do not edit by hand. -->

A scenario is a TOML file describing one design point: host, shifting masses, orbit, truth environment and
aerodynamics, on-board estimate, controller, mass driver, integrator, outputs, campaign and dispersions.
Examples: `examples/qf_detumble_sphere.toml` (paper, 3-DOF detumbling), `examples/pid_yaw_sphere.toml`
(paper, 1-DOF yaw PID), `examples/quick_sphere.toml` (smoke test). Check a file with
`shiftmass check FILE.toml` (exit code 2 and one line per problem when it is invalid; `--resolved` prints
every default filled in).

Rules:

- **Units** are in the key names (`_m`, `_km`, `_deg`, `_h`, `_hz`, `_s`, `_kg`, ...); keys without a suffix
  are dimensionless. Degrees, km, hours, days and Hz appear only in the file and are converted once to SI
  in the typed objects (`shiftmass.simulation.scenario`).
- **Unknown sections and keys are rejected** (with a "did you mean" suggestion), as are keys that do not
  apply to the chosen kind (e.g. `radius_m` for a box host). Every error names the key path
  (`masses[1].travel_m`), the value and what is allowed; all problems of a file are reported together.
- **One quantity, one key**: where a quantity can be given in two ways (`duration_orbits` or `duration_s`,
  `d_p_over_radius` or `d_mp_m`, `mass_kg` or `mass_fraction`, `travel_m` or `travel_over_radius`), giving
  both is an error.
- **Defaults** below are filled in the resolved scenario that a campaign stores (`Scenario.to_dict()`,
  `shiftmass check --resolved`); it reads back to the same scenario and its sha256 identifies it.
- Mass axes are unit vectors within {AXIS_TOLERANCE:g} and are then normalised exactly.
"""

CROSS_KEY_HEADER = """\
## Checks across keys

After the per-key checks above:
"""

OVERRIDES = """\
## Overrides and sweeps

`with_overrides(scenario, {"host.radius_m": 0.25, "masses[0].mass_fraction": 0.05})` and
`sweep_grid(scenario, {"key": [v1, v2], ...})` (Cartesian product, last key fastest; `shiftmass sweep
--set key=v1,v2`) set keys by path: `section.key`, `masses[i].key`, or a key of an inline table
(`environment.activity.f107`, `dispersions.cd.std`). Overrides apply to the keys *as written in the file*
and the result is validated again, so derived defaults (driver limits from the radius, `dt_s` from the
driver rate) follow the overridden keys. Setting one key of a one-of pair removes the other
(`masses[0].mass_kg` replaces a `mass_fraction`). Command-line values use TOML syntax (`0.1`, `4`,
`"hwm14"`, `[0.1, 0.2]`, `{distribution = "normal", mean = 2.2, std = 0.22}`); a bare word (`low`,
`corotation`) is a string. All design points of a sweep share the campaign seed, so sample i sees the same
dispersions at every point (common random numbers).
"""


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _default(section: Section, key: Key) -> str:
    if isinstance(key.default, Derived):
        return key.default.text
    if key.default == REQUIRED:
        return "**required**"
    if key.default == UNSET:
        group = section.group_of(key.name)
        if group is not None:
            others = ", ".join(f"`{name}`" for name in group.keys if name != key.name)
            return f"— (or {others})"
        return "— (nominal)"
    return f"`{toml_value(key.default)}`"


def _section(section: Section) -> list[str]:
    brackets = f"[[{section.name}]]" if section.array else f"[{section.name}]"
    need = "required" if section.required else "optional"
    lines = [f"## `{brackets}` ({need})", "", section.description, ""]
    for group in section.groups:
        names = " or ".join(f"`{name}`" for name in group.keys)
        amount = "exactly one" if group.required else "at most one"
        condition = f" (when {group.applies.text(section.name)})" if group.applies else ""
        lines.append(f"- Give {amount} of {names}{condition}.")
    if section.groups:
        lines.append("")
    lines += ["| key | type | unit | default | allowed | description |", "|---|---|---|---|---|---|"]
    for key in section.keys:
        description = key.description
        if key.applies is not None:
            description += f" Only when {key.applies.text(section.name)}."
        cells = [f"`{key.name}`", key.kind.type_name, key.unit or "–", _default(section, key), key.kind.allowed(),
                 description]
        lines.append("| " + " | ".join(_cell(cell) for cell in cells) + " |")
    return lines + [""]


def _dispersions() -> list[str]:
    forms = " or ".join(f'`{{distribution = "{name}", {", ".join(params)}}}`'
                        for name, params in DISTRIBUTION_PARAMETERS.items())
    lines = [
        "## Dispersion values and sampling",
        "",
        f"Each dispersed quantity is a plain number (fixed) or {forms}. A normal needs `std` > 0 and its `mean` "
        "inside the quantity's allowed range; its draws are **truncated** to that range (accommodation in "
        "[0, 1], C_D > 0, F10.7 and Ap ≥ 0) by inverse-CDF sampling, so no probability piles up at the bounds "
        "and no draw is rejected. A uniform needs `low` < `high`, both in the range.",
        "",
        "Sample i uses `numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))` — the i-th child of "
        "`SeedSequence(seed).spawn(n)` for any n > i — so it depends only on (`campaign.seed`, i). Every "
        f"sample draws the same block of {DRAW_SLOTS} uniform variates, whatever is dispersed, in this order, "
        "and each quantity uses only its own slots; enabling or changing one dispersion never changes the "
        "others:",
        "",
        "| slots | quantity | use |",
        "|---|---|---|",
    ]
    slot = 0
    for name, count, use in DRAW_ORDER:
        slots = f"{slot}" if count == 1 else f"{slot}–{slot + count - 1}"
        lines.append(f"| {slots} | {_cell(name)} | {_cell(use)} |")
        slot += count
    lines += [
        "",
        "The initial attitude is q_OB (B0 relative to the orbit frame, scalar-first); the initial rate is the "
        "angular velocity of B0 relative to the orbit frame (B0 components), so `aligned` with rate 0 starts "
        "in the steady state of the paper's 1-DOF runs.",
        "",
    ]
    return lines


def render() -> str:
    """The full text of docs/scenario.md."""
    lines = [INTRODUCTION]
    for section in SCHEMA:
        lines += _section(section)
    lines += [CROSS_KEY_HEADER]
    lines += [f"- {rule}" for rule in CROSS_KEY_RULES]
    lines += [""]
    lines += _dispersions()
    lines += [OVERRIDES]
    return "\n".join(lines).rstrip() + "\n"


def main() -> None:
    print(render(), end="")


if __name__ == "__main__":
    main()
