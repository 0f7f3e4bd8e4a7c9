"""Sizing: the smallest shifting-mass design that meets requirements with a stated confidence.

A requirement is "metric ≤ limit" on a per-sample campaign metric (``max_abs_euler[yaw]``,
``max_abs_travel[y]``, ``stabilisation_time``, …; :mod:`shiftmass.simulation.statistics`), to hold for
``coverage`` of the runs with ``confidence`` — a one-sided Wilks tolerance bound
(:func:`statistics.requirement_met`), failed samples counting as violations.

Linear answers, instant, no Monte Carlo (the ``--estimate`` path imports neither statistics nor xarray):

- :func:`linear_estimate`: the static balance of Eq. (37) over the scenario's nominal flow
  (:func:`nominal_flow`): a mass moving along body j (k) must shift the CoM by d_p tan ψ_flow
  (d_p tan θ_flow) to cancel the aerodynamic torque, so its travel is that shift × M_total/m.
- :func:`closed_loop_estimate`: the linear closed loop of Eqs. (38)–(42) under the engine's yaw PID design
  (:func:`pid_yaw_model`, :func:`linear_closed_loop`): travel and pointing error of the nominal run and the
  smallest mass fraction whose travel fits the rails; model error :data:`CLOSED_LOOP_MODEL_ERROR`.

Searches, every evaluated design a campaign with the scenario's seed (common random numbers;
:func:`campaign_evaluator`, staged sample counts with early rejection), monotonicity checked on the
evaluated designs with a fallback to the whole grid:

- :func:`monotone_search` (one variable: bisection, optionally from the linear prediction) and
  :func:`screened_search` (the same on first-stage verdicts, then full counts at the frontier);
- :func:`frontier_search` (two variables: the grid refined around the frontier; least objective, by default
  total shifting mass in the CLI).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the estimate path (``shiftmass size --estimate``) imports neither statistics nor xarray
    import xarray as xr

    from shiftmass.simulation.statistics import RequirementCheck

COVERAGE = 0.99
CONFIDENCE = 0.95
"""Defaults of ``--coverage`` / ``--confidence`` (the same as ``statistics.COVERAGE`` / ``CONFIDENCE``)."""

UNITS = {"": 1.0, "rad": 1.0, "deg": float(np.pi / 180.0), "m": 1.0, "cm": 1e-2, "mm": 1e-3, "s": 1.0,
         "min": 60.0, "h": 3600.0, "N m s": 1.0}
_REQUIREMENT = re.compile(r"^\s*([A-Za-z_]+)(?:\[([^\]]+)\])?\s*<=\s*([-+0-9.eE]+)\s*([A-Za-z ]*)\s*$")


@dataclass(frozen=True)
class Requirement:
    """``metric[component] ≤ limit`` (SI) for ``coverage`` of the runs with ``confidence``."""

    metric: str
    component: str | None
    limit: float
    text: str

    @property
    def label(self) -> str:
        return self.metric if self.component is None else f"{self.metric}[{self.component}]"

    def values(self, metrics: xr.Dataset) -> np.ndarray:
        """Per-sample values of this requirement's metric component in ``metrics`` (dimension sample)."""
        if self.metric not in metrics:
            raise ValueError(f"requirement {self.text!r}: no metric {self.metric!r}; choose one of "
                             f"{sorted(name for name in metrics.data_vars if name not in ('failed', 'reason'))}")
        variable = metrics[self.metric]
        components = [dim for dim in variable.dims if dim != "sample"]
        if not components:
            if self.component is not None:
                raise ValueError(f"requirement {self.text!r}: {self.metric} has no components")
            return np.asarray(variable.values, dtype=float)
        names = [str(value) for value in variable[components[0]].values]
        if self.component not in names:
            raise ValueError(f"requirement {self.text!r}: choose {self.metric}[…] among {names}")
        return np.asarray(variable.isel({components[0]: names.index(self.component)}).values, dtype=float)


def parse_requirement(text: str) -> Requirement:
    """``"max_abs_euler[yaw] <= 0.5 deg"`` → Requirement (units: rad, deg, m, cm, mm, s, min, h)."""
    match = _REQUIREMENT.match(text)
    if not match:
        raise ValueError(f"requirement {text!r}: expected 'METRIC[COMPONENT] <= VALUE [UNIT]', e.g. "
                         "'max_abs_euler[yaw] <= 0.5 deg'")
    metric, component, value, unit = match.groups()
    unit = unit.strip()
    if unit not in UNITS:
        raise ValueError(f"requirement {text!r}: unit {unit!r} unknown; use one of {sorted(u for u in UNITS if u)}")
    return Requirement(metric, component, float(value) * UNITS[unit], text)


# ---------------------------------------------------------------------------------------------------------
# Linear (static-balance) estimate


@dataclass(frozen=True)
class LinearEstimate:
    """Eq. (37) on the nominal track, per mass: the CoM shift needed (m), the travel it takes with the
    scenario's masses (m), the travel limit (m) and the smallest mass fraction m/M_host that keeps the
    travel within it (NaN if the CoM shift alone exceeds the limit)."""

    mass: str
    flow_angle: str
    com_shift: float
    travel: float
    travel_limit: float
    mass_fraction: float
    min_mass_fraction: float


NOMINAL_FLOW_STEP_S = 30.0
"""Grid (s) of the nominal flow the estimates read: the air models' grid of the environment track
(``track.MODEL_STEP_S``), evaluated directly (no splines, no compiled kernels: the estimate path stays light)."""


def nominal_flow(scenario, step: float = NOMINAL_FLOW_STEP_S):
    """The truth environment of the nominal orbit (epoch, activity, wind, atmosphere of the scenario) every
    ``step`` s over the run: ``EnvironmentSamples`` with the flow angles, speed and density."""
    from shiftmass.models.environment.track import evaluate_environment
    from shiftmass.simulation.scenario import build_orbit

    duration = scenario.orbit.duration
    t = np.linspace(0.0, duration, max(4, int(np.ceil(duration / step)) + 1))
    return evaluate_environment(build_orbit(scenario), t, scenario.environment.activity, scenario.environment.wind,
                                scenario.environment.atmosphere, channels=frozenset())


def _sphere_host(scenario, what: str):
    from shiftmass.simulation.scenario import SphereHostSpec

    if not isinstance(scenario.host, SphereHostSpec):
        raise ValueError(f"the {what} needs a sphere host (d_p along the flow); this scenario's host is "
                         f"{type(scenario.host).__name__}")
    return scenario.host


def linear_estimate(scenario, flow=None) -> list[LinearEstimate]:
    """Static torque balance (Eq. 37) of each shifting mass over the scenario's nominal environment
    (:func:`nominal_flow`, or ``flow`` given).

    With the attitude held at the orbit frame, a flow at sideslip ψ_f (pitch θ_f) gives a yaw (pitch) torque
    F d_p sin ψ_f about the system CoM, cancelled when the CoM moves by d_p tan ψ_f across the flow: a mass m
    on body j (k) moves it by m s / M_total, so |s| = |d_p| max|tan ψ_f| M_total / m. For a travel limit
    s_max the mass needed is m = a (M_total − m)/(s_max − a), a = |d_p| max|tan ψ_f|."""
    host = _sphere_host(scenario, "linear estimate")
    samples = nominal_flow(scenario) if flow is None else flow
    host_mass = host.mass
    total = host_mass + sum(mass.mass for mass in scenario.masses)
    results = []
    for mass in scenario.masses:
        axis = np.abs(np.asarray(mass.axis, dtype=float))
        if axis[1] >= axis[2]:
            name, angle = "psi_flow", samples.psi_flow  # across the flow in the yaw plane: yaw torque
        else:
            name, angle = "theta_flow", samples.theta_flow
        shift = abs(host.d_p) * float(np.abs(np.tan(angle)).max())
        limit = min(abs(mass.s_min), abs(mass.s_max))
        others = total - mass.mass
        needed = shift * others / (limit - shift) if limit > shift else float("nan")
        results.append(LinearEstimate(mass=mass.name, flow_angle=name, com_shift=shift, travel=shift * total / mass.mass,
                                      travel_limit=limit, mass_fraction=mass.mass / host_mass,
                                      min_mass_fraction=needed / host_mass))
    return results


# ---------------------------------------------------------------------------------------------------------
# Linear closed loop (Eqs. 38-42 with the yaw PID)


CLOSED_LOOP_MODEL_ERROR = {"travel": 0.03, "pointing": 0.05}
"""Stated model error of :func:`closed_loop_estimate` (relative, on max |travel| and max |ψ| of the nominal
run; measured against the full simulation in tests/test_sizing.py): what the linear loop leaves out — the
mass driver's servo and rate limits, the 1 Hz sampling of the PID, the mass's own dynamics and the
geometric nonlinearity (sin/cos of the flow angles, the inertia change with travel)."""


@dataclass(frozen=True)
class ClosedLoopEstimate:
    """The linear closed loop of Eqs. (38)–(42) under the yaw PID the engine designs, driven by the nominal
    flow: design ``natural_frequency`` ω_n and ``crossover`` (rad/s), PID ``gains`` (k_p, k_i, k_d), the
    run's ``max_travel`` (m, unlimited rails), ``max_pointing`` and ``rms_pointing`` (rad), the Eq. (37)
    ``static_travel`` (m), whether the unlimited travel exceeds the rails (``saturates``) and the smallest
    mass fraction m/M_host whose linear travel fits within them (NaN: none)."""

    mass: str
    natural_frequency: float
    crossover: float
    gains: tuple[float, float, float]
    max_travel: float
    max_pointing: float
    rms_pointing: float
    static_travel: float
    travel_limit: float
    mass_fraction: float
    min_mass_fraction: float

    @property
    def saturates(self) -> bool:
        return self.max_travel > self.travel_limit


def pid_yaw_model(scenario, density: float, speed: float):
    """(YawModel, (k_p, k_i, k_d), crossover) of the scenario's yaw PID as the engine designs it: Eqs. (40)–(42)
    on the on-board estimate (ρ̂ ``density``, Ĉ_D, the inertial ``speed`` at the start, A = π R²)."""
    from shiftmass.models.control.pid_yaw import YawModel, design_pid, design_pid_for_bandwidth
    from shiftmass.simulation.scenario import PidYawSpec, build_mass_system

    spec = scenario.controller
    if not isinstance(spec, PidYawSpec):
        raise ValueError(f"the linear closed-loop estimate needs controller.kind = \"pid_yaw\" (Eqs. 38-42); this "
                         f"scenario's is {spec.kind!r}")
    host = _sphere_host(scenario, "linear closed-loop estimate")
    system = build_mass_system(scenario)
    mass = system.masses[0]
    drag = 0.5 * density * scenario.estimate.cd * np.pi * host.radius**2 * speed**2
    model = YawModel.from_paper(system.host.inertia[2, 2], system.host.mass, mass.mass, mass.home[0], mass.home[1],
                                drag, system.host.d_c)
    if spec.closed_loop_bandwidth_factor is None:
        crossover = spec.crossover_factor * model.natural_frequency
        gains = design_pid(model, crossover, spec.phase_margin)
    else:
        gains = design_pid_for_bandwidth(model, spec.closed_loop_bandwidth_factor * model.natural_frequency,
                                         spec.phase_margin)
        crossover = math.nan
    return model, gains, crossover


def linear_closed_loop(model_of_drag: Callable[[float], object], gains, t: np.ndarray, drag: np.ndarray,
                       psi_flow: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ψ(t), y(t)) of the linearised yaw loop from rest: ``I' ψ̈ = k (ψ_f − ψ) + b y`` (Eq. 37 with ψ' = ψ_f − ψ;
    k, b of Eqs. 41–42 at the truth drag D(t); ``model_of_drag(D)`` → YawModel at drag D (N)) under the PID
    ``y = −(k_p ψ + k_i ∫ψ + k_d ψ̇)``. D and ψ_f are given at the uniform times ``t``; over each interval they
    are held at their mean and the state advanced exactly (matrix exponential of the augmented system,
    through the eigen-decomposition of all intervals at once)."""
    kp, ki, kd = gains
    unit = model_of_drag(1.0)  # k and b are proportional to the drag: their values per newton
    h = float(t[1] - t[0])
    d = 0.5 * (drag[1:] + drag[:-1])
    flow = 0.5 * (psi_flow[1:] + psi_flow[:-1])
    n = len(d)
    k, b = d * unit.stiffness / unit.inertia, d * unit.gain / unit.inertia
    system = np.zeros((n, 4, 4))  # state (ψ, ψ̇, ∫ψ), input ψ_f
    system[:, 0, 1] = 1.0
    system[:, 1, 0] = -k - b * kp
    system[:, 1, 1] = -b * kd
    system[:, 1, 2] = -b * ki
    system[:, 1, 3] = k
    system[:, 2, 0] = 1.0
    values, vectors = np.linalg.eig(system * h)
    step = np.real(vectors @ (np.exp(values)[:, :, None] * np.linalg.inv(vectors)))
    states = np.zeros((n + 1, 3))
    state = np.zeros(3)
    for i in range(n):
        state = step[i, :3, :3] @ state + step[i, :3, 3] * flow[i]
        states[i + 1] = state
    psi = states[:, 0]
    return psi, -(kp * psi + ki * states[:, 2] + kd * states[:, 1])


def closed_loop_estimate(scenario, flow=None) -> ClosedLoopEstimate:
    """The linear closed loop (Eqs. 38–42, the engine's PID design) over the nominal run from the ideal
    attitude: the travel and pointing error the dispersion-free run would show without rail limits, and the
    smallest mass fraction whose travel fits within the rails (the PID gains scale with M/μ, so the loop —
    hence ψ(t) — hardly changes with the mass while the travel scales with M_total/m; solved by a few
    re-evaluations). Model error: :data:`CLOSED_LOOP_MODEL_ERROR`."""
    from shiftmass.models.control.pid_yaw import YawModel
    from shiftmass.simulation.scenario import build_mass_system, estimated_density, with_overrides

    host = _sphere_host(scenario, "linear closed-loop estimate")
    if len(scenario.masses) != 1:
        raise ValueError(f"the linear closed-loop estimate is the 1-DOF yaw loop of one mass; this scenario has "
                         f"{len(scenario.masses)}")
    samples = nominal_flow(scenario) if flow is None else flow
    density = estimated_density(scenario)
    speed = float(np.linalg.norm(samples.v_eci[0]))
    truth_cd = scenario.aerodynamics.cd if scenario.aerodynamics.model == "fixed_cd" else scenario.estimate.cd
    drag = 0.5 * samples.density * truth_cd * np.pi * host.radius**2 * samples.speed**2  # truth D(t), nominal

    def run(point):
        system = build_mass_system(point)
        mass = system.masses[0]
        model, gains, crossover = pid_yaw_model(point, density, speed)

        def model_of_drag(d):
            return YawModel.from_paper(system.host.inertia[2, 2], system.host.mass, mass.mass, mass.home[0],
                                       mass.home[1], d, system.host.d_c)

        psi, travel = linear_closed_loop(model_of_drag, gains, samples.t_s, drag, samples.psi_flow)
        return model, gains, crossover, psi, float(np.abs(travel).max())

    model, gains, crossover, psi, max_travel = run(scenario)
    mass = scenario.masses[0]
    host_mass = host.mass
    limit = min(abs(mass.s_min), abs(mass.s_max))
    needed, travel_at = mass.mass, max_travel
    for _ in range(3):  # travel ≈ c (M + m)/m: solve for the limit, re-evaluate, repeat
        c = travel_at * needed / (host_mass + needed)
        if not limit > c:
            needed = math.nan
            break
        needed = c * host_mass / (limit - c)
        travel_at = run(with_overrides(scenario, {"masses[0].mass_fraction": needed / host_mass}))[4]
    (static,) = linear_estimate(scenario, samples)
    return ClosedLoopEstimate(mass=mass.name, natural_frequency=model.natural_frequency, crossover=crossover,
                              gains=tuple(float(g) for g in gains), max_travel=max_travel,
                              max_pointing=float(np.abs(psi).max()), rms_pointing=float(np.sqrt(np.mean(psi**2))),
                              static_travel=static.travel, travel_limit=limit, mass_fraction=mass.mass / host_mass,
                              min_mass_fraction=needed / host_mass)


# ---------------------------------------------------------------------------------------------------------
# Monte Carlo evaluation of designs and the monotone search


@dataclass(frozen=True)
class Evaluation:
    """One evaluated design: the variable's ``value`` (and the second variable's, ``second``, in a
    two-variable search), the per-requirement checks and whether all hold."""

    value: float
    checks: tuple[RequirementCheck, ...]
    directory: str = ""
    second: float | None = None
    screened: bool | None = None
    """A screening verdict (first stage only): True = not yet hopeless (provisional), False = hopeless
    (final); None for a full evaluation."""

    @property
    def feasible(self) -> bool:
        if self.screened is not None:
            return self.screened
        return all(check.met for check in self.checks)

    @property
    def worst_margin(self) -> float:
        """Smallest relative margin (limit − bound)/|limit| over the requirements (negative: violated; −∞ on a
        failed sample or with too few samples for a bound)."""
        return min((check.margin / abs(check.limit) if check.limit else check.margin) if np.isfinite(check.bound)
                   else -np.inf for check in self.checks)


class _Evaluated:
    evaluations: list[Evaluation]

    @property
    def best(self) -> Evaluation:
        """The evaluation closest to feasibility: the largest worst margin, then the smallest share of runs
        above a limit (designs without a bound)."""
        return max(self.evaluations, key=lambda e: (e.worst_margin,
                                                    -max(c.n_exceeding / max(c.n, 1) for c in e.checks)))


@dataclass
class SearchResult(_Evaluated):
    """The smallest feasible grid value (``answer``; None if none), every evaluation, and what the search
    found out about monotonicity (``monotone``, ``notes``)."""

    answer: float | None
    evaluations: list[Evaluation]
    monotone: bool
    used_grid: bool
    notes: list[str] = field(default_factory=list)


MARGIN_TOLERANCE = 1e-3
"""A relative margin that shrinks by less than this as the design grows counts as flat, not as a violation of
monotonicity (e.g. the pointing error of a controller that commands the CoM shift hardly depends on the mass)."""


def monotone_search(grid: Sequence[float], evaluate: Callable[[float], Evaluation],
                    margin_tolerance: float = MARGIN_TOLERANCE, start: int | None = None,
                    exhaustive: bool = False) -> SearchResult:
    """Smallest value of the ascending ``grid`` whose design is feasible, assuming feasibility grows with the
    value (more mass, more travel, …). Bisection over the grid indices (the top first: if it fails nothing
    does); with ``start`` (the grid index a linear estimate predicts) that index first, then its lower
    neighbour — if it fails and ``start`` passes, that is the answer in two evaluations — and bisection on
    the side the two point to. Then the evaluated points are checked for a monotone pattern — infeasible
    below, feasible above, and the worst relative margin non-decreasing within ``margin_tolerance`` — and on
    a violation every grid point is evaluated and the smallest feasible one is the answer. Each value is
    evaluated once (``evaluate`` is called with grid values). ``exhaustive``: evaluate the whole grid
    first (no monotonicity assumed; the check is still reported)."""
    grid = [float(value) for value in grid]
    if not grid or any(b <= a for a, b in zip(grid, grid[1:])):
        raise ValueError(f"grid {grid}: needs at least one value, strictly increasing")
    done: dict[int, Evaluation] = {}

    def at(index: int) -> Evaluation:
        if index not in done:
            done[index] = evaluate(grid[index])
        return done[index]

    def bisect(low: int, high: int) -> int:  # low infeasible (or −1), high feasible
        while high - low > 1:
            middle = (low + high) // 2
            if at(middle).feasible:
                high = middle
            else:
                low = middle
        return high

    notes = []
    top = len(grid) - 1
    answer_index: int | None
    if exhaustive:
        for index in range(len(grid)):
            at(index)
        answer_index = next((index for index in range(len(grid)) if done[index].feasible), None)
        notes.append("evaluated the whole grid (--grid)")
    elif start is not None:
        first = min(max(int(start), 0), top)
        if at(first).feasible:
            if first == 0 or not at(first - 1).feasible:
                answer_index = first
            else:
                answer_index = 0 if at(0).feasible else bisect(0, first - 1)
        else:
            answer_index = bisect(first, top) if first < top and at(top).feasible else None
    elif at(top).feasible:
        answer_index = 0 if at(0).feasible else bisect(0, top)
    else:
        answer_index = None
    monotone = _is_monotone(done, margin_tolerance)
    used_grid = exhaustive
    if not monotone:
        notes.append("non-monotone response: feasibility or margin does not grow with the variable at the evaluated "
                     f"points {sorted(grid[i] for i in done)}; evaluated the whole grid")
        for index in range(len(grid)):
            at(index)
        feasible = [index for index in range(len(grid)) if done[index].feasible]
        answer_index = feasible[0] if feasible else None
        used_grid = True
    evaluations = [done[index] for index in sorted(done)]
    if answer_index is None:
        notes.append("no design within the range meets every requirement")
    return SearchResult(answer=None if answer_index is None else grid[answer_index], evaluations=evaluations,
                        monotone=monotone and _is_monotone(done, margin_tolerance), used_grid=used_grid, notes=notes)


@dataclass
class FrontierResult(_Evaluated):
    """Two design variables: the ``answer`` (first, second) — the feasible grid point of least ``objective``,
    ties to the smaller first then second value; None if none — the ``frontier`` (for every second value,
    the smallest feasible first value or None), every evaluation, and the monotonicity findings."""

    answer: tuple[float, float] | None
    objective: float | None
    frontier: list[tuple[float, float | None]]
    evaluations: list[Evaluation]
    monotone: bool
    used_grid: bool
    notes: list[str] = field(default_factory=list)


def refinement_order(count: int) -> list[int]:
    """Indices 0 … count − 1 coarse to fine: the last, the first, then the middles of the intervals left
    (breadth first), so every index is bracketed by evaluated neighbours when its turn comes."""
    order = [count - 1] + ([0] if count > 1 else [])
    intervals = [(0, count - 1)]
    while intervals:
        following = []
        for low, high in intervals:
            if high - low > 1:
                middle = (low + high) // 2
                order.append(middle)
                following += [(low, middle), (middle, high)]
        intervals = following
    return order


def frontier_search(first: Sequence[float], second: Sequence[float], evaluate: Callable[[float, float], Evaluation],
                    objective: Callable[[float, float], float] | None = None,
                    margin_tolerance: float = MARGIN_TOLERANCE) -> FrontierResult:
    """The feasible point of least ``objective`` (default: the first value) on the grid ``first`` × ``second``
    (both ascending), assuming feasibility grows with each variable. The grid is refined around the frontier:
    the columns (second values) are taken coarse to fine (:func:`refinement_order`); in each, the first
    values not yet implied by an evaluated design — a feasible design makes every design above and to the
    right feasible, an infeasible one every design below and to the left infeasible — are bisected, so the
    frontier of the columns already done brackets the next. Every grid point is decided this way; the
    evaluated pairs are then checked for monotonicity (feasibility and, within ``margin_tolerance``, the
    worst margin never fall from a design to one that is larger in both variables), and on a violation the
    whole grid is evaluated. The answer is evaluated if only implied (its margins are reported)."""
    first, second = [float(v) for v in first], [float(v) for v in second]
    for name, grid in (("first", first), ("second", second)):
        if not grid or any(b <= a for a, b in zip(grid, grid[1:])):
            raise ValueError(f"{name} grid {grid}: needs at least one value, strictly increasing")
    objective = objective or (lambda a, b: a)
    done: dict[tuple[int, int], Evaluation] = {}

    def at(i: int, j: int) -> Evaluation:
        if (i, j) not in done:
            done[(i, j)] = evaluate(first[i], second[j])
        return done[(i, j)]

    def implied(i: int, j: int) -> bool | None:
        for (a, b), evaluation in done.items():
            if evaluation.feasible and a <= i and b <= j:
                return True
            if not evaluation.feasible and a >= i and b >= j:
                return False
        return None

    n1, n2 = len(first), len(second)
    notes = []
    if at(n1 - 1, n2 - 1).feasible:
        for j in refinement_order(n2):
            while True:
                unknown = [i for i in range(n1) if implied(i, j) is None]
                if not unknown:
                    break
                at(unknown[len(unknown) // 2], j)
    monotone = _is_monotone_2d(done, margin_tolerance)
    used_grid = not monotone
    if used_grid:
        notes.append("non-monotone response: feasibility or margin falls from a design to a larger one at the "
                     "evaluated points; evaluated the whole grid")
        for i in range(n1):
            for j in range(n2):
                at(i, j)

    def feasible(i: int, j: int) -> bool:
        return done[(i, j)].feasible if used_grid else bool(implied(i, j))

    frontier = [(second[j], next((first[i] for i in range(n1) if feasible(i, j)), None)) for j in range(n2)]
    candidates = [(objective(first[i], second[j]), first[i], second[j], i, j)
                  for i in range(n1) for j in range(n2) if feasible(i, j)]
    answer, value = None, None
    if candidates:
        value, a, b, i, j = min(candidates)
        at(i, j)
        answer = (a, b)
    else:
        notes.append("no design within the ranges meets every requirement")
    evaluations = [done[key] for key in sorted(done)]
    return FrontierResult(answer=answer, objective=value, frontier=frontier, evaluations=evaluations,
                          monotone=monotone and _is_monotone_2d(done, margin_tolerance), used_grid=used_grid,
                          notes=notes)


def _is_monotone_2d(done: dict[tuple[int, int], Evaluation], tolerance: float) -> bool:
    for (a, b), low in done.items():
        for (c, d), high in done.items():
            if (a, b) != (c, d) and a <= c and b <= d:
                if low.feasible and not high.feasible:
                    return False
                m, n = low.worst_margin, high.worst_margin
                if n < m - tolerance and not (np.isinf(m) and np.isinf(n)):
                    return False
    return True


def _is_monotone(done: dict[int, Evaluation], tolerance: float) -> bool:
    ordered = [done[index] for index in sorted(done)]
    feasible = [evaluation.feasible for evaluation in ordered]
    margins = [evaluation.worst_margin for evaluation in ordered]
    pattern_ok = all(not a or b for a, b in zip(feasible, feasible[1:]))  # once feasible, stays feasible
    margins_ok = all(b >= a - tolerance or (np.isinf(a) and np.isinf(b)) for a, b in zip(margins, margins[1:]))
    return pattern_ok and margins_ok


SYMMETRIC_TRAVEL_KEYS = ("travel_m", "travel_over_radius")
"""Interval keys a sizing variable may name with one number v: the travel becomes [−v, v]."""
FIRST_STAGE_FRACTION = 0.125
"""A design first runs this fraction of its sample count: exceedances in it that no count up to the ceiling
could absorb reject it at once (common random numbers: those runs are the first runs of every larger count)."""


def design_overrides(keys: Sequence[str], values: Sequence[float]) -> dict:
    """The scenario overrides of one design: ``{key: value}``, with a symmetric interval [−v, v] for a
    ``masses[i].travel_m`` / ``travel_over_radius`` key given one number."""
    overrides = {}
    for key, value in zip(keys, values):
        interval = key.rsplit(".", 1)[-1] in SYMMETRIC_TRAVEL_KEYS
        overrides[key] = [-float(value), float(value)] if interval else float(value)
    return overrides


def allowed_exceedances(n: int, coverage: float, confidence: float) -> int:
    """Most runs above the limit among ``n`` with which the one-sided bound can still hold (−1: n is too
    small for any bound): n − r, r the order of the Wilks bound (``statistics.tolerance_order``)."""
    from shiftmass.simulation.statistics import samples_needed, tolerance_order

    if n < samples_needed(coverage, confidence):
        return -1
    return n - tolerance_order(n, coverage, confidence)


def campaign_evaluator(scenario, key: str | Sequence[str], requirements: Sequence[Requirement], out_dir: Path,
                       executor="serial", coverage: float = COVERAGE, confidence: float = CONFIDENCE,
                       workers: int | None = None, max_samples: int | None = None) -> Callable[..., Evaluation]:
    """``evaluate(value)`` (or ``evaluate(first, second)`` for two keys): the campaign of ``scenario`` with
    the key(s) set (:func:`design_overrides`), run (or resumed) in a sub-directory of ``out_dir`` with the
    scenario's seed (common random numbers across designs: sample i has the same draws in every design), and
    its requirement checks on the per-sample metrics. ``executor``: a name or an executor object shared by
    every design (left open).

    Samples are spent where the decision needs them: a design starts with the scenario's sample count, raised
    to the :func:`statistics.samples_needed` of the bound, after a first stage of
    :data:`FIRST_STAGE_FRACTION` of it that rejects the design when it already holds more runs above a limit
    than the largest count allowed (``max_samples``, default 4 × the start) could absorb
    (:func:`allowed_exceedances`). While a requirement fails but could still pass at the ceiling, the count
    is doubled. Each count is its own campaign directory ``…/KEY=VALUE/samples=N``."""
    from shiftmass.simulation.campaign import SUMMARY_VARIABLES, design_point_name, load_campaign, run_campaign
    from shiftmass.simulation.scenario import with_overrides
    from shiftmass.simulation.statistics import requirement_met, samples_needed

    keys = (key,) if isinstance(key, str) else tuple(key)
    start = max(scenario.campaign.samples, samples_needed(coverage, confidence))
    ceiling = 4 * start if max_samples is None else max(int(max_samples), start)
    absorbable = allowed_exceedances(ceiling, coverage, confidence)
    first_stage = max(1, int(np.ceil(FIRST_STAGE_FRACTION * start)))

    def checks_of(directory: Path):
        metrics = load_campaign(directory)[SUMMARY_VARIABLES].load()
        failed = np.asarray(metrics["failed"].values, dtype=bool)
        return tuple(requirement_met(requirement.values(metrics), requirement.limit, coverage, confidence, failed)
                     for requirement in requirements)

    def run(values, counts, screen=False) -> Evaluation:
        if len(values) != len(keys):
            raise ValueError(f"evaluate: {len(keys)} value(s) for {list(keys)}, got {list(values)}")
        point = with_overrides(scenario, design_overrides(keys, values))
        name = design_point_name(0, dict(zip(keys, values)))[4:]
        for samples in counts:
            directory = Path(out_dir) / name / f"samples={samples}"
            run_campaign(point, directory, executor=executor, samples=samples, progress=False, workers=workers)
            checks = checks_of(directory)
            hopeless = any(c.n_exceeding > absorbable for c in checks)
            if hopeless or (samples >= start and all(c.met for c in checks)):
                break
        return Evaluation(value=float(values[0]), checks=checks, directory=str(directory),
                          second=float(values[1]) if len(values) > 1 else None,
                          screened=(not hopeless) if screen and not (samples >= start and not hopeless) else None)

    full = ([first_stage] if first_stage < start else []) + [start]
    while full[-1] * 2 <= ceiling:
        full.append(full[-1] * 2)

    def evaluate(*values: float) -> Evaluation:
        return run(values, full)

    def screen(*values: float) -> Evaluation:
        """The first stage only: ``feasible`` False when hopeless (final), True when not yet (provisional)."""
        return run(values, full[:1], screen=True)

    evaluate.screen = screen
    return evaluate


def screened_search(grid: Sequence[float], evaluate: Callable[[float], Evaluation],
                    screen: Callable[[float], Evaluation], start: int | None = None,
                    margin_tolerance: float = MARGIN_TOLERANCE) -> SearchResult:
    """:func:`monotone_search` in two passes, so that full sample counts go to the frontier only: first on
    the ``screen`` verdicts (the first stage of every design: "hopeless" is final, "not yet" provisional)
    from ``start``, giving the smallest design not yet hopeless; then the full evaluation from there (its
    lower neighbour is already decided: hopeless). The hopeless designs are part of the result (their
    first-stage evaluations), the provisional ones are not (their campaigns stay on disk)."""
    first = monotone_search(grid, screen, margin_tolerance, start=start)
    if first.answer is None:
        return first
    second = monotone_search(grid, evaluate, margin_tolerance, start=list(map(float, grid)).index(first.answer))
    values = {e.value for e in second.evaluations}
    evaluations = sorted(second.evaluations + [e for e in first.evaluations if not e.feasible and e.value not in values],
                         key=lambda e: e.value)
    done = dict(enumerate(evaluations))
    monotone = second.monotone and first.monotone and _is_monotone(done, margin_tolerance)
    notes = [note for note in first.notes + second.notes if "no design" not in note or second.answer is None]
    if not monotone and not second.used_grid:
        notes.append("non-monotone response across the screening and the full evaluations")
    return SearchResult(answer=second.answer, evaluations=evaluations, monotone=monotone,
                        used_grid=first.used_grid or second.used_grid, notes=list(dict.fromkeys(notes)))


def linear_travel_map(estimates: dict[float, ClosedLoopEstimate], fractions: Sequence[float]) -> np.ndarray:
    """The linear closed loop's max |travel| (m) at every altitude (km → estimate) and mass fraction m/M_host:
    the loop ψ(t) does not change with the mass (the PID gains scale with M/μ) and the travel scales with
    M_total/m = (1 + f)/f, from the estimate's own mass fraction f₀ (checked against re-evaluations in
    tests/test_sizing.py). Shape (altitudes, fractions)."""
    f = np.asarray(fractions, dtype=float)
    return np.array([[estimate.max_travel * ((1.0 + x) / x) / ((1.0 + estimate.mass_fraction) / estimate.mass_fraction)
                      for x in f] for estimate in estimates.values()])


def evaluations_dataset(results: dict, keys: str | Sequence[str], requirements: Sequence[Requirement],
                        coverage: float, confidence: float, grids: Sequence[Sequence[float]] = (),
                        estimates: dict[float, ClosedLoopEstimate] | None = None,
                        static: dict[float, float] | None = None, caption: str = "",
                        objective: str = "") -> xr.Dataset:
    """Every evaluated design of a search per altitude (km → SearchResult or FrontierResult) as one dataset,
    dimension ``point``; the answer per altitude (and, with two variables, the frontier); with
    ``estimates`` the linear closed loop's smallest mass fraction and its travel over (altitude, fraction)
    on a fine grid of the first variable (the chart's contours); ``static``: Eq. (37)'s smallest mass
    fraction per altitude."""
    import xarray as xr

    keys = (keys,) if isinstance(keys, str) else tuple(keys)
    two = len(keys) == 2
    altitudes = np.array(list(results), dtype=float)
    rows = [(altitude, evaluation) for altitude, result in results.items() for evaluation in result.evaluations]
    labels = [requirement.label for requirement in requirements]

    def per_requirement(attribute: str) -> np.ndarray:
        return np.array([[getattr(check, attribute) for check in evaluation.checks] for _, evaluation in rows],
                        dtype=float).reshape(len(rows), len(labels))

    def answer(result, index):
        return np.nan if result.answer is None else (result.answer if not two else result.answer[index])

    data = {
        "altitude_km": ("point", np.array([altitude for altitude, _ in rows], dtype=float), {"units": "km"}),
        "value": ("point", np.array([evaluation.value for _, evaluation in rows]), {"long_name": keys[0]}),
        "feasible": ("point", np.array([evaluation.feasible for _, evaluation in rows])),
        "worst_margin": ("point", np.array([evaluation.worst_margin for _, evaluation in rows]),
                         {"long_name": "smallest relative margin (limit − bound)/|limit| (−inf: no bound)"}),
        "samples": ("point", np.array([evaluation.checks[0].n for _, evaluation in rows])),
        "bound": (("point", "requirement"), per_requirement("bound"),
                  {"long_name": f"one-sided tolerance bound ({100 * coverage:g} % of runs, {100 * confidence:g} % "
                                "confidence; +inf: on a failed sample), SI"}),
        "limit": ("requirement", np.array([requirement.limit for requirement in requirements]), {"units": "SI"}),
        "confidence_achieved": (("point", "requirement"), per_requirement("confidence_achieved")),
        "answer": ("altitude", np.array([answer(r, 0) for r in results.values()], dtype=float),
                   {"long_name": f"{keys[0]} of the answer (NaN: none within the range)"}),
        "monotone": ("altitude", np.array([result.monotone for result in results.values()])),
    }
    coords = {"requirement": labels, "altitude": ("altitude", altitudes, {"units": "km"})}
    if two:
        data["value_2"] = ("point", np.array([evaluation.second for _, evaluation in rows]), {"long_name": keys[1]})
        data["answer_2"] = ("altitude", np.array([answer(r, 1) for r in results.values()], dtype=float),
                            {"long_name": f"{keys[1]} of the answer (NaN: none)"})
        data["frontier"] = (("altitude", "second"),
                            np.array([[np.nan if v is None else v for _, v in r.frontier] for r in results.values()],
                                     dtype=float),
                            {"long_name": f"smallest feasible {keys[0]} per {keys[1]} (NaN: none)"})
        coords["second"] = ("second", np.asarray(grids[1], dtype=float), {"long_name": keys[1]})
    if grids:
        coords["grid"] = ("grid", np.asarray(grids[0], dtype=float), {"long_name": f"grid of {keys[0]}"})
    if static:
        data["static_min_fraction"] = ("altitude", np.array([static.get(a, np.nan) for a in altitudes], dtype=float),
                                       {"long_name": "smallest m/M for the rails, static balance (Eq. 37)"})
    if estimates:
        low, high = (float(grids[0][0]), float(grids[0][-1])) if grids else (0.001, 0.1)
        predicted = [e.min_mass_fraction for e in estimates.values() if np.isfinite(e.min_mass_fraction)]
        fractions = np.geomspace(max(min([low, *(0.5 * v for v in predicted)]), 1e-5), high, 60)
        data["linear_min_fraction"] = ("altitude", np.array([estimates[a].min_mass_fraction if a in estimates
                                                             else np.nan for a in altitudes], dtype=float),
                                       {"long_name": "smallest m/M for the rails, linear closed loop (Eqs. 38-42)"})
        data["linear_max_pointing"] = ("altitude", np.array([estimates[a].max_pointing if a in estimates else np.nan
                                                             for a in altitudes], dtype=float),
                                       {"units": "rad", "long_name": "max |ψ| of the nominal run, linear closed loop"})
        ordered = {a: estimates[a] for a in altitudes if a in estimates}
        if len(ordered) == len(altitudes):
            data["linear_travel"] = (("altitude", "fraction"), linear_travel_map(ordered, fractions),
                                     {"units": "m", "long_name": "max |travel| of the nominal run, linear closed "
                                                                 "loop, unlimited rails"})
            coords["fraction"] = ("fraction", fractions, {"long_name": "m/M_host"})
            data["linear_travel"][2]["travel_limit_m"] = float(next(iter(ordered.values())).travel_limit)
    return xr.Dataset(data, coords=coords, attrs={
        "variable": keys[0], **({"variable_2": keys[1]} if two else {}), "coverage": coverage,
        "confidence": confidence, "requirements": "; ".join(requirement.text for requirement in requirements),
        "objective": objective, "caption": caption})
