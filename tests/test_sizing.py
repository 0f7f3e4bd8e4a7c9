"""``shiftmass size``: the static-balance estimate (Eq. 37), the monotone search against a brute-force sweep
with the same samples, monotonicity checks, infeasible requirements."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr
import pytest

from shiftmass.analyses.pid_study import RADIUS, scenario_document
from shiftmass.cli.main import main
from shiftmass.simulation.campaign import SUMMARY_VARIABLES, load_campaign, read_sweep, run_sweep
from shiftmass.simulation.engine import prepare
from shiftmass.simulation.scenario import parse_scenario, with_overrides
from shiftmass.simulation import statistics
from shiftmass.simulation.engine import build_sample, simulate_sample
from shiftmass.simulation.sizing import (CLOSED_LOOP_MODEL_ERROR, Evaluation, campaign_evaluator, closed_loop_estimate,
                                         frontier_search, linear_closed_loop, refinement_order, screened_search, linear_estimate, monotone_search, nominal_flow,
                                         parse_requirement, pid_yaw_model)
from shiftmass.simulation.statistics import RequirementCheck, requirement_met


def paper_point(samples: int = 2, orbits: float = 4.0, altitude: float = 300.0):
    return parse_scenario(scenario_document(altitude, 0.03, 0.03, samples, orbits), source="test_sizing")


def test_linear_estimate_is_the_static_balance_of_the_paper_10cm_case():
    """Issue 14's hand calculation: 7.7 % of R at 300 km, m/M = 3 %, d_p = 3 % R; and the smallest mass
    fraction it returns puts the travel exactly at the limit."""
    scenario = paper_point()
    (estimate,) = linear_estimate(scenario)
    assert estimate.flow_angle == "psi_flow" and estimate.mass_fraction == pytest.approx(0.03)
    assert round(100.0 * estimate.travel / RADIUS, 1) == 7.7
    psi = prepare(scenario).nominal_track.samples.psi_flow  # the engine's track: 1 s grid, splined air models
    shift = scenario.host.d_p * np.abs(np.tan(psi)).max()
    assert estimate.com_shift == pytest.approx(shift, rel=1e-3)  # the estimate reads the flow every 30 s
    assert estimate.travel == pytest.approx(estimate.com_shift * (1 + 0.03) / 0.03, rel=1e-12)  # M_total / m
    resized = with_overrides(scenario, {"masses[0].mass_fraction": estimate.min_mass_fraction})
    (again,) = linear_estimate(resized)
    assert again.travel == pytest.approx(estimate.travel_limit, rel=1e-9)


def synthetic(threshold: float, margins=None):
    """evaluate(v): feasible iff v ≥ threshold (or per-value margins), counting the calls."""
    calls = []

    def evaluate(value: float) -> Evaluation:
        calls.append(value)
        margin = (value - threshold) if margins is None else margins[value]
        check = RequirementCheck(met=margin >= 0, limit=1.0, bound=1.0 - margin, margin=margin, n=300, n_exceeding=0,
                                 n_needed=299, coverage=0.99, confidence=0.95, confidence_achieved=0.95)
        return Evaluation(value=value, checks=(check,))

    return evaluate, calls


@pytest.mark.parametrize("threshold", [0.0, 0.05, 0.31, 0.5, 0.95, 1.0])
def test_bisection_finds_the_smallest_feasible_grid_value(threshold):
    grid = np.round(np.linspace(0.0, 1.0, 21), 12)
    evaluate, calls = synthetic(threshold)
    result = monotone_search(grid, evaluate)
    brute = min(v for v in grid if v >= threshold)
    assert result.answer == brute and result.monotone and not result.used_grid
    assert len(calls) == len(set(calls)) <= 2 + int(np.ceil(np.log2(len(grid))))  # bisection, not the grid


def test_infeasible_everywhere_is_an_answer_with_the_best_reached():
    grid = [0.1, 0.2, 0.4]
    evaluate, calls = synthetic(10.0)
    result = monotone_search(grid, evaluate)
    assert result.answer is None and calls == [0.4]  # the largest design fails: nothing smaller can pass
    assert result.best.value == 0.4 and "no design" in result.notes[0]


def test_non_monotone_response_is_reported_and_the_grid_decides():
    """The bisection sees 5 (margin 0.3), 1 (−1) and 3 (0.5 > 0.3: the margin shrinks as the design grows),
    so it does not trust the pattern: the whole grid is evaluated and 4 (infeasible) confirms it."""
    grid = [1.0, 2.0, 3.0, 4.0, 5.0]
    margins = {1.0: -1.0, 2.0: -0.5, 3.0: 0.5, 4.0: -0.1, 5.0: 0.3}
    evaluate, calls = synthetic(0.0, margins)
    result = monotone_search(grid, evaluate)
    assert calls[:3] == [5.0, 1.0, 3.0]
    assert not result.monotone and result.used_grid and "non-monotone" in result.notes[0]
    assert sorted(calls) == grid and result.answer == 3.0


def test_search_equals_brute_force_sweep_with_common_random_numbers(tmp_path):
    """A small real problem: the 1-DOF sphere, 4 samples of 0.1 orbit, "max |travel| ≤ L for half the runs
    with 50 % confidence" over four mass fractions. The brute force is an ordinary sweep over the same
    grid (same seed: the same C_D draws); the search must return its smallest feasible point, at two
    altitudes."""
    grid = [0.01, 0.02, 0.03, 0.04]
    for altitude in (300.0, 400.0):
        scenario = paper_point(samples=4, orbits=0.1, altitude=altitude)
        sweep = run_sweep(scenario, {"masses[0].mass_fraction": grid}, tmp_path / f"sweep{altitude:g}",
                          executor="serial", progress=False)
        bounds = []
        for entry in read_sweep(sweep)["points"]:
            metrics = load_campaign(sweep / entry["directory"])[SUMMARY_VARIABLES].load()
            bounds.append(metrics)
        travel = [m["max_abs_travel"].sel(mass="y").values for m in bounds]
        failed = [m["failed"].values for m in bounds]
        limit = 0.5 * (np.median(travel[1]) + np.median(travel[2]))  # between the 2 % and 3 % designs
        feasible = [requirement_met(t, limit, 0.5, 0.5, f).met for t, f in zip(travel, failed)]
        brute = grid[feasible.index(True)]
        requirement = parse_requirement(f"max_abs_travel[y] <= {float(1e3 * limit)!r} mm")
        evaluate = campaign_evaluator(scenario, "masses[0].mass_fraction", [requirement], tmp_path / f"size{altitude:g}",
                                      coverage=0.5, confidence=0.5, max_samples=4)  # the sweep's 4 samples
        result = monotone_search(grid, evaluate)
        assert result.answer == brute == 0.03 and result.monotone
        screened = screened_search(grid, evaluate, evaluate.screen)  # first stages, then full counts
        assert screened.answer == brute and screened.monotone
        for evaluation in result.evaluations:  # same samples as the sweep point of the same value
            index = grid.index(evaluation.value)
            assert evaluation.feasible == feasible[index]
            assert evaluation.checks[0].bound == requirement_met(travel[index], requirement.limit, 0.5, 0.5,
                                                                 failed[index]).bound


def test_cli_estimate_and_bad_requirements(tmp_path, capsys):
    path = tmp_path / "paper.toml"
    path.write_text(paper_point().to_toml())
    assert main(["size", str(path), "--estimate", "--altitudes", "300,350", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [row["altitude_km"] for row in rows] == [300.0, 350.0]
    assert round(100.0 * rows[0]["travel_m"] / RADIUS, 1) == 7.7
    for arguments, message in (
            (["--require", "max_abs_euler[yaw] < 1 deg", "--vary", "masses[0].mass_fraction=0.01..0.05"], "<="),
            (["--require", "max_abs_euler[yaw] <= 1 furlong", "--vary", "masses[0].mass_fraction=0.01..0.05"], "unit"),
            (["--require", "max_abs_euler[yaw] <= 1 deg", "--vary", "masses[0].mass_fraction=0.05..0.01"], "LOW < HIGH"),
            (["--require", "max_abs_euler[yaw] <= 1 deg"], "--vary"),
            (["--require", "max_abs_euler[yaw] <= 1 deg", "--vary", "masses[0].mass_fractio=0.01..0.05"], "mass_fractio"),
    ):
        assert main(["size", str(path), *arguments, "--out", str(tmp_path / "out")]) == 2
        assert message in capsys.readouterr().err, arguments
    assert not (tmp_path / "out").exists()


def test_undecided_designs_get_more_samples_with_the_same_draws(tmp_path):
    """A design whose bound fails only for want of samples (1 of 4 runs above the limit, within the 30 % the
    requirement allows, but the 70 %/50 % bound of 4 runs is their largest) is run again with twice the
    samples; the first 4 are the same runs (common random numbers)."""
    scenario = paper_point(samples=4, orbits=0.1)
    key = "masses[0].mass_fraction"
    first = campaign_evaluator(scenario, key, [parse_requirement("max_abs_travel[y] <= 1 m")], tmp_path / "a",
                               coverage=0.8, confidence=0.5, max_samples=4)(0.03)
    assert first.feasible and first.checks[0].n == 4  # every run within 1 m: decided with 4
    travel_4 = load_campaign(first.directory)["max_abs_travel"].sel(mass="y").values
    limit = float(np.sort(travel_4)[-1]) * (1 - 1e-9)  # the largest of 4 just above the limit
    evaluation = campaign_evaluator(scenario, key, [parse_requirement(f"max_abs_travel[y] <= {limit!r} m")],
                                    tmp_path / "b", coverage=0.7, confidence=0.5, max_samples=16)(0.03)
    # 1 of 4 above (25 % ≤ 30 %) is undecided at 4 samples: the count doubles until decided or 16
    assert evaluation.checks[0].n in (8, 16) and evaluation.directory.endswith(f"samples={evaluation.checks[0].n}")
    travel_n = load_campaign(evaluation.directory)["max_abs_travel"].sel(mass="y").values
    np.testing.assert_array_equal(travel_n[:4], travel_4)


def test_cli_search_writes_the_evaluated_designs_and_answers_infeasible_with_exit_0(tmp_path, capsys):
    path = tmp_path / "paper.toml"
    path.write_text(paper_point(samples=4, orbits=0.1).to_toml())
    common = ["size", str(path), "--vary", "masses[0].mass_fraction=0.01..0.03", "--steps", "3", "--coverage", "0.5",
              "--confidence", "0.5", "--max-samples", "4", "--executor", "serial", "--json"]
    assert main([*common, "--require", "max_abs_travel[y] <= 1e-6 mm", "--out", str(tmp_path / "none")]) == 0
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    assert row["answer"] is None and not row["feasible"] and "no design" in row["notes"][0]
    # the first stages (1 run each) cannot rule the designs out (1 run above the limit can still pass at 4),
    # so the full search starts at the smallest, fails, and the largest fails too: nothing between is tried
    assert [e["value"] for e in row["evaluated"]] == [0.01, 0.03] and all(e["samples"] == 4 for e in row["evaluated"])
    assert main([*common, "--require", "max_abs_travel[y] <= 1 m", "--require", "max_abs_euler[yaw] <= 90 deg",
                 "--out", str(tmp_path / "easy")]) == 0
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    assert row["answer"] == 0.01 and row["monotone"] and len(row["requirements"]) == 2
    # the linear closed loop predicts the smallest value (its travel fits, |ψ| ≪ 90°): evaluated first, and
    # nothing below it exists, so it is the only design run
    assert row["linear"]["predicted_grid_value"] == 0.01 and [e["value"] for e in row["evaluated"]] == [0.01]
    with xr.open_dataset(tmp_path / "easy" / "size.nc", engine="h5netcdf") as data:
        assert data.value.values.tolist() == [0.01] and data.feasible.values.all()
        assert data.requirement.values.tolist() == ["max_abs_travel[y]", "max_abs_euler[yaw]"]
        assert float(data.answer.sel(altitude=300.0)) == 0.01
        assert data.attrs["caption"].startswith("What was run") and "Eqs. 38–42" in data.attrs["caption"]
        assert float(data.linear_min_fraction.sel(altitude=300.0)) == pytest.approx(
            closed_loop_estimate(paper_point(samples=4, orbits=0.1)).min_mass_fraction, rel=1e-9)
    assert (tmp_path / "easy" / "size.png").stat().st_size > 10_000


def test_cli_two_variables_writes_the_frontier_and_the_least_mass_design(tmp_path, capsys):
    """Mass fraction × symmetric travel on a 2 × 2 grid (4 samples of 0.1 orbit): every design meets a loose
    pointing requirement, so the least total shifting mass is the smallest fraction with the shorter travel,
    and the frontier is the smallest fraction at both travels; the chart gets its frontier panel."""
    path = tmp_path / "paper.toml"
    path.write_text(paper_point(samples=4, orbits=0.1).to_toml())
    assert main(["size", str(path), "--vary", "masses[0].mass_fraction=0.01..0.03", "--vary",
                 "masses[0].travel_over_radius=0.2..0.9", "--steps", "2", "--coverage", "0.5", "--confidence", "0.5",
                 "--max-samples", "4", "--executor", "serial", "--require", "max_abs_euler[yaw] <= 90 deg", "--json",
                 "--out", str(tmp_path / "two")]) == 0
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    host_mass = paper_point().host.mass
    assert row["answer"] == [0.01, 0.2] and row["objective_total_shifting_mass_kg"] == pytest.approx(0.01 * host_mass)
    assert row["frontier"] == [{"second": 0.2, "smallest_first": 0.01}, {"second": 0.9, "smallest_first": 0.01}]
    with xr.open_dataset(tmp_path / "two" / "size.nc", engine="h5netcdf") as data:
        assert data.attrs["variable_2"] == "masses[0].travel_over_radius"
        assert data.frontier.sel(altitude=300.0).values.tolist() == [0.01, 0.01]
    assert main(["size", str(path), "--vary", "masses[0].mass_fraction=0.01..0.03", "--vary",
                 "masses[0].travel_over_radius=0.2..0.9", "--steps", "2,3,4", "--require",
                 "max_abs_euler[yaw] <= 90 deg"]) == 2
    assert "--steps" in capsys.readouterr().err


def test_a_flat_margin_is_not_a_monotonicity_violation():
    """The PID's pointing error hardly depends on the mass (it commands the CoM shift): margins that shrink by
    1e-7 of the limit as the mass grows are flat, so the bisection is trusted (measured on the paper case)."""
    grid = [1.0, 2.0, 3.0, 4.0, 5.0]
    margins = {v: 0.42 - 1e-7 * v for v in grid}
    evaluate, calls = synthetic(0.0, margins)
    result = monotone_search(grid, evaluate)
    assert result.monotone and not result.used_grid and result.answer == 1.0 and calls == [5.0, 1.0]


def test_defaults_are_the_statistics_defaults():
    from shiftmass.simulation import sizing

    assert (sizing.COVERAGE, sizing.CONFIDENCE) == (statistics.COVERAGE, statistics.CONFIDENCE)


def test_linear_closed_loop_equals_python_control_at_constant_drag():
    """At constant drag the loop is LTI: ψ/ψ_f = k/(I's² + k + b C(s)) (Eqs. 38–42, C the PID), y = −C ψ;
    python-control's forced_response of the same transfer functions (an independent solver) on the paper's
    300 km design, driven by a ψ_f with the orbit's period plus a step."""
    control = pytest.importorskip("control")
    scenario = paper_point()
    flow = nominal_flow(scenario)
    model, gains, _ = pid_yaw_model(scenario, 2e-11, float(np.linalg.norm(flow.v_eci[0])))
    kp, ki, kd = gains
    drag = model.stiffness / scenario.host.d_p  # D of the design (x0 = 0: k = D d_c)
    t = np.arange(0.0, 4 * 5400.0 + 1.0, 10.0)
    psi_flow = np.radians(0.2) * np.sin(2 * np.pi * t / 5400.0) + np.radians(0.05) * (t > 3000.0)

    def model_of_drag(d):
        return type(model)(model.inertia, model.stiffness * d / drag, model.gain * d / drag)

    psi, travel = linear_closed_loop(model_of_drag, gains, t, np.full_like(t, drag), psi_flow)
    s = control.tf("s")
    pid = kp + ki / s + kd * s
    plant = model.stiffness / (model.inertia * s**2 + model.stiffness)
    to_psi = control.feedback(plant, pid * (model.gain / model.stiffness))
    reference = control.forced_response(to_psi, t, psi_flow).outputs
    travel_ref = control.forced_response(control.minreal(-pid * to_psi, verbose=False), t, psi_flow).outputs
    assert np.abs(psi - reference).max() < 2e-3 * np.abs(reference).max()
    assert np.abs(travel - travel_ref).max() < 2e-3 * np.abs(travel_ref).max()


def test_closed_loop_estimate_agrees_with_the_simulation_on_the_paper_10cm_case():
    """Issue 14: the paper's 10 cm case at 300 km, m/M = 3 %, d_p = 3 % R, paper profile, the dispersion-free
    run (C_D = Ĉ_D = 2.2): the linear closed loop predicts the simulated max |travel| and max |ψ| within the
    stated model error; the static balance is the hand calculation (7.7 % of R). The PID it analyses is the
    engine's (same gains). Its smallest mass fraction for the ±0.9 R rails is the simulated answer: 3 % more
    mass keeps the travel inside the rails, 3 % less runs it into them."""
    document = scenario_document(300.0, 0.03, 0.03, 1, 1.0)
    document["dispersions"] = {}
    scenario = parse_scenario(document, source="test_sizing")
    estimate = closed_loop_estimate(scenario)
    assert round(100.0 * estimate.static_travel / RADIUS, 1) == 7.7
    controller = build_sample(scenario, 0).controller
    assert estimate.gains == pytest.approx((controller.kp, controller.ki, controller.kd), rel=1e-12)
    run = simulate_sample(scenario, 0)
    travel = float(np.abs(run.travel.values).max())
    pointing = float(np.abs(run.euler.sel(axis="yaw").values).max())
    assert abs(estimate.max_travel / travel - 1.0) < CLOSED_LOOP_MODEL_ERROR["travel"], (estimate.max_travel, travel)
    assert abs(estimate.max_pointing / pointing - 1.0) < CLOSED_LOOP_MODEL_ERROR["pointing"], (estimate, pointing)
    assert round(100.0 * travel / RADIUS, 1) == 7.6  # the loop's travel: 2 % below the static balance
    limit = estimate.travel_limit
    for factor, inside in ((1.0 + CLOSED_LOOP_MODEL_ERROR["travel"], True),
                           (1.0 - CLOSED_LOOP_MODEL_ERROR["travel"], False)):
        point = with_overrides(scenario, {"masses[0].mass_fraction": factor * estimate.min_mass_fraction})
        reached = float(np.abs(simulate_sample(point, 0).travel.values).max())
        assert (reached < limit * (1.0 - 1e-6)) == inside and reached > 0.9 * limit, (factor, reached, limit)


def synthetic_2d(feasible_at, margins=None):
    """evaluate(a, b) on a feasibility predicate (or a margin table), counting the calls."""
    calls = []

    def evaluate(a: float, b: float) -> Evaluation:
        calls.append((a, b))
        margin = (1.0 if feasible_at(a, b) else -1.0) if margins is None else margins[(a, b)]
        check = RequirementCheck(met=margin >= 0, limit=1.0, bound=1.0 - margin, margin=margin, n=300, n_exceeding=0,
                                 n_needed=299, coverage=0.99, confidence=0.95, confidence_achieved=0.95)
        return Evaluation(value=a, second=b, checks=(check,))

    return evaluate, calls


def test_refinement_order_visits_every_index_once_coarse_to_fine():
    assert refinement_order(1) == [0] and refinement_order(2) == [1, 0]
    assert refinement_order(9) == [8, 0, 4, 2, 6, 1, 3, 5, 7]
    for n in range(1, 20):
        assert sorted(refinement_order(n)) == list(range(n))


@pytest.mark.parametrize("seed", range(12))
def test_frontier_search_equals_brute_force_on_monotone_staircases(seed):
    """Random monotone feasible sets (a staircase frontier: the smallest feasible first index never grows
    with the second) on a 9 × 6 grid, objective = first value × (1 + second / 10): the search returns the
    brute-force minimum and the whole frontier, with fewer evaluations than the grid."""
    rng = np.random.default_rng(seed)
    first, second = [float(v) for v in range(1, 10)], [float(v) for v in range(1, 7)]
    steps = np.sort(rng.integers(0, 11, size=len(second)))[::-1]  # frontier index per column (≥ 9: none)
    threshold = {b: (first[steps[j]] if steps[j] < len(first) else np.inf) for j, b in enumerate(second)}

    def feasible_at(a, b):
        return a >= threshold[b]

    def objective(a, b):
        return a * (1 + b / 10)

    evaluate, calls = synthetic_2d(feasible_at)
    result = frontier_search(first, second, evaluate, objective=objective)
    brute = [(objective(a, b), a, b) for a in first for b in second if feasible_at(a, b)]
    assert result.answer == (None if not brute else min(brute)[1:])
    assert result.frontier == [(b, threshold[b] if np.isfinite(threshold[b]) else None) for b in second]
    assert result.monotone and not result.used_grid and len(calls) == len(set(calls)) < len(first) * len(second)


def test_frontier_search_reports_a_non_monotone_response_and_evaluates_the_grid():
    """The largest design (3, 3) has a smaller margin (0.2) than (2, 3) (0.5), which the refinement
    evaluates next: the margin falls as the design grows, so the pattern is not trusted and the whole grid
    decides."""
    first, second = [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]
    margins = {(a, b): (0.5 if a >= 2.0 else -1.0) for a in first for b in second}
    margins[(3.0, 3.0)] = 0.2
    evaluate, calls = synthetic_2d(None, margins)
    result = frontier_search(first, second, evaluate)
    assert calls[:2] == [(3.0, 3.0), (2.0, 3.0)]
    assert not result.monotone and result.used_grid and "non-monotone" in result.notes[0]
    assert sorted(calls) == sorted((a, b) for a in first for b in second)
    assert result.answer == (2.0, 1.0) and result.frontier == [(1.0, 2.0), (2.0, 2.0), (3.0, 2.0)]


def test_two_variable_search_equals_brute_force_sweep_with_common_random_numbers(tmp_path):
    """The 1-DOF sphere (4 samples of 0.1 orbit) sized on mass fraction × symmetric travel ±v R for
    |ψ| ≤ 0.4° (half the runs, 50 % confidence; a small mass or short rails saturate and the sphere
    weathervanes towards the flow): an ordinary sweep over the same 3 × 3 grid with the same seed is the
    brute force; the search returns its least-total-mass feasible point (ties to the shorter travel) and its
    frontier, evaluating fewer designs."""
    first, second = [0.01, 0.02, 0.04], [0.05, 0.1, 0.15]
    keys = ("masses[0].mass_fraction", "masses[0].travel_over_radius")
    scenario = paper_point(samples=4, orbits=0.1)
    sweep = run_sweep(scenario, {keys[0]: first, keys[1]: [[-v, v] for v in second]}, tmp_path / "sweep",
                      executor="serial", progress=False)
    requirement = parse_requirement("max_abs_euler[yaw] <= 0.4 deg")
    feasible = {}
    for entry, (a, b) in zip(read_sweep(sweep)["points"], [(a, b) for a in first for b in second]):
        metrics = load_campaign(sweep / entry["directory"])[SUMMARY_VARIABLES].load()
        feasible[(a, b)] = requirement_met(requirement.values(metrics), requirement.limit, 0.5, 0.5,
                                           metrics["failed"].values).met
    host_mass = scenario.host.mass
    brute = min((a * host_mass, a, b) for (a, b), ok in feasible.items() if ok)
    evaluate = campaign_evaluator(scenario, keys, [requirement], tmp_path / "size", coverage=0.5, confidence=0.5,
                                  max_samples=4)
    result = frontier_search(first, second, evaluate, objective=lambda a, b: a * host_mass)
    assert result.answer == brute[1:] == (0.02, 0.1)
    assert result.frontier == [(b, min((a for a in first if feasible[(a, b)]), default=None)) for b in second]
    assert result.monotone and len(result.evaluations) < len(first) * len(second)
    for evaluation in result.evaluations:
        assert evaluation.feasible == feasible[(evaluation.value, evaluation.second)]


def test_exhaustive_grid_finds_the_feasible_island_a_bisection_would_miss():
    """A non-monotone response whose largest value fails: the bisection answers "none" after one design (it
    trusts monotonicity); ``exhaustive`` evaluates every value, reports the non-monotone pattern and finds
    the island."""
    grid = [1.0, 2.0, 3.0, 4.0]
    margins = {1.0: -1.0, 2.0: 0.2, 3.0: 0.1, 4.0: -0.3}
    evaluate, calls = synthetic(0.0, margins)
    assert monotone_search(grid, evaluate).answer is None and calls == [4.0]
    evaluate, calls = synthetic(0.0, margins)
    result = monotone_search(grid, evaluate, exhaustive=True)
    assert calls == grid and result.answer == 2.0 and result.used_grid and not result.monotone


@pytest.mark.parametrize("hopeless_below, feasible_from", [(0.0, 0.0), (0.2, 0.5), (0.5, 0.5), (0.5, 0.95), (0.3, 2.0)])
def test_screened_search_spends_full_counts_only_at_the_frontier(hopeless_below, feasible_from):
    """Screening verdicts (hopeless below one threshold, provisional above) then full evaluations (feasible
    from a second, larger threshold): the answer is the brute-force one, and the designs evaluated in full
    are the screened frontier and the few above it, not the whole bisection."""
    grid = list(np.round(np.linspace(0.0, 1.0, 21), 12))
    full_calls, screen_calls = [], []

    def make(calls, threshold, screened):
        def evaluate(value):
            calls.append(value)
            ok = value >= threshold
            check = RequirementCheck(met=ok, limit=1.0, bound=0.5 if ok else 2.0, margin=0.5 if ok else -1.0, n=300,
                                     n_exceeding=0, n_needed=299, coverage=0.99, confidence=0.95,
                                     confidence_achieved=0.95)
            return Evaluation(value=value, checks=(check,), screened=ok if screened else None)
        return evaluate

    def full(value):  # hopeless designs are decided by their first stage in the full evaluation too
        return make(full_calls, hopeless_below, True)(value) if value < hopeless_below else \
            make(full_calls, feasible_from, False)(value)

    result = screened_search(grid, full, make(screen_calls, hopeless_below, True))
    brute = next((v for v in grid if v >= feasible_from), None)
    assert result.answer == brute
    assert len(screen_calls) <= 2 + int(np.ceil(np.log2(len(grid))))
    if brute is not None:
        assert min(full_calls) >= grid[max(0, grid.index(min(v for v in grid if v >= hopeless_below)) - 1)]
