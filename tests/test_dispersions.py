"""Dispersions: per-sample seeds independent of the sample count, fixed variate layout (one dispersion never
moves another), common random numbers across sweeps, uniform SO(3) attitudes, truncated normals, units."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from shiftmass.simulation.dispersions import (
    DRAW_ORDER,
    DRAW_SLOTS,
    draw_sample,
    sample_seed,
    uniform_direction,
    uniform_quaternion,
)
from shiftmass.simulation.scenario import parse_scenario, sweep_grid, with_overrides
from shiftmass.simulation.scenario.sections import Normal
from scenario_support import PAPER_DISPERSIONS as ALL_DISPERSED

BASE = {
    "scenario": {"name": "draws"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [{"name": "y", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]}],
    "orbit": {"altitude_km": 300.0, "argument_of_latitude_deg": 30.0},
    "aerodynamics": {"model": "fixed_cd"},
    "controller": {"kind": "pid_yaw"},
    "campaign": {"seed": 20240621, "samples": 10},
}



def scenario_with(dispersions: dict, **sections):
    return parse_scenario({**copy.deepcopy(BASE), "dispersions": dispersions, **sections})


def rotation_angle(q) -> np.ndarray:
    return 2.0 * np.arccos(np.clip(np.abs(np.asarray(q)[..., 0]), 0.0, 1.0))


def angle_cdf(theta):
    """CDF of the rotation angle of a uniform rotation: density (1 − cos θ)/π on [0, π]."""
    return (theta - np.sin(theta)) / np.pi


@pytest.mark.parametrize("seed, n", [(0, 1), (0, 7), (12345, 100), (2**40 + 3, 33)])
def test_sample_seed_is_the_spawned_child(seed, n):
    children = np.random.SeedSequence(seed).spawn(n)
    for i in range(n):
        mine = sample_seed(seed, i)
        assert mine.spawn_key == children[i].spawn_key
        assert np.array_equal(mine.generate_state(8), children[i].generate_state(8))
        assert np.array_equal(np.random.default_rng(mine).random(5), np.random.default_rng(children[i]).random(5))


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3"])
def test_sample_seed_rejects_bad_index(bad):
    with pytest.raises(ValueError, match="index"):
        sample_seed(0, bad)


def test_layout_covers_every_slot():
    assert DRAW_SLOTS == sum(count for _, count, _ in DRAW_ORDER) == 40


def test_draws_depend_only_on_seed_and_index():
    scenario = scenario_with(ALL_DISPERSED)
    many = with_overrides(scenario, {"campaign.samples": 100_000, "campaign.batch_size": 7})
    for i in (0, 3, 9):
        assert draw_sample(scenario, i) == draw_sample(many, i) == draw_sample(scenario, i)
    assert draw_sample(scenario, 1) != draw_sample(scenario, 2)
    other_seed = with_overrides(scenario, {"campaign.seed": 1})
    assert draw_sample(other_seed, 1).cd != draw_sample(scenario, 1).cd


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**63 - 1), st.integers(0, 10**9), st.integers(1, 10**6))
def test_draws_are_deterministic_per_seed_and_index(seed, index, samples):
    scenario = with_overrides(scenario_with(ALL_DISPERSED), {"campaign.seed": seed, "campaign.samples": samples})
    draw = draw_sample(scenario, index)
    assert draw == draw_sample(scenario, index)
    assert draw == draw_sample(with_overrides(scenario, {"campaign.samples": samples + 17}), index)
    u = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,))).random(DRAW_SLOTS)
    assert draw.ap == pytest.approx(50.0 * u[4])


def test_the_generator_of_sample_i_is_the_documented_one():
    scenario = scenario_with(ALL_DISPERSED)
    u = np.random.default_rng(np.random.SeedSequence(BASE["campaign"]["seed"]).spawn(10)[4]).random(DRAW_SLOTS)
    draw = draw_sample(scenario, 4)
    assert draw.epoch_offset_s == pytest.approx((-30.0 + 60.0 * u[1]) * 86400.0)
    assert draw.argument_of_latitude_rad == pytest.approx(2 * math.pi * u[2])
    assert draw.ap == pytest.approx(50.0 * u[4])
    assert draw.q_OB == pytest.approx(uniform_quaternion(*u[5:8]))
    assert np.linalg.norm(draw.initial_rate_rad_s) == pytest.approx(math.radians(0.5 * u[8]))


def test_nominal_values_when_nothing_is_dispersed():
    scenario = scenario_with({})
    draw = draw_sample(scenario, 5)
    assert draw.cd == 2.2 and draw.accommodation is None
    assert draw.epoch_offset_s == 0.0
    assert draw.argument_of_latitude_rad == pytest.approx(math.radians(30.0))
    assert (draw.f107, draw.f107a, draw.ap) == (140.0, 140.0, 15.0)
    assert draw.q_OB == (1.0, 0.0, 0.0, 0.0) and draw.initial_rate_rad_s == (0.0, 0.0, 0.0)
    assert draw.activity.f107 == 140.0


def test_fixed_numbers_replace_the_nominal_values():
    draw = draw_sample(scenario_with({"cd": 2.5, "f107": 90.0, "orbit_phase_deg": 180.0, "epoch_offset_days": 2.0,
                                      "initial_rate_deg_s": 0.2}), 0)
    assert (draw.cd, draw.f107) == (2.5, 90.0)
    assert draw.argument_of_latitude_rad == pytest.approx(math.pi)
    assert draw.epoch_offset_s == 2.0 * 86400.0
    assert np.linalg.norm(draw.initial_rate_rad_s) == pytest.approx(math.radians(0.2))


def test_sentman_truth_disperses_accommodation():
    sentman = {"model": "sentman", "accommodation": 0.9}
    nominal = draw_sample(scenario_with({}, aerodynamics=sentman), 0)
    assert nominal.cd is None and nominal.accommodation == 0.9
    spread = [draw_sample(scenario_with({"accommodation": {"distribution": "normal", "mean": 0.95, "std": 0.1}},
                                        aerodynamics=sentman), i).accommodation for i in range(300)]
    assert 0.0 <= min(spread) and max(spread) <= 1.0 and max(spread) > 0.99
    assert len(set(spread)) == 300  # no draws piled up at the bound


@settings(max_examples=40, deadline=None)
@given(st.sets(st.sampled_from(sorted(ALL_DISPERSED))), st.sampled_from(sorted(ALL_DISPERSED)),
       st.integers(0, 50))
def test_enabling_one_dispersion_never_changes_the_others(enabled, extra, index):
    before = draw_sample(scenario_with({k: ALL_DISPERSED[k] for k in enabled - {extra}}), index)
    after = draw_sample(scenario_with({k: ALL_DISPERSED[k] for k in enabled | {extra}}), index)
    fields = {"cd": ["cd"], "epoch_offset_days": ["epoch_offset_s"], "orbit_phase_deg": ["argument_of_latitude_rad"],
              "f107": ["f107"], "ap": ["ap"], "initial_attitude": ["q_OB"], "initial_rate_deg_s": ["initial_rate_rad_s"]}
    for key, names in fields.items():
        if key != extra:
            for name in names:
                assert getattr(before, name) == getattr(after, name), name


def test_rate_direction_does_not_depend_on_the_attitude_setting():
    rates = {}
    for attitude in ("aligned", "uniform_so3"):
        scenario = scenario_with({"initial_attitude": attitude, "initial_rate_deg_s": 0.3})
        rates[attitude] = draw_sample(scenario, 2).initial_rate_rad_s
    assert rates["aligned"] == rates["uniform_so3"]


def test_sweep_design_points_share_the_draws():
    points = sweep_grid(scenario_with(ALL_DISPERSED), {"host.radius_m": [0.1, 0.25], "orbit.altitude_km": [250, 400]})
    for index in range(5):
        draws = [draw_sample(point, index) for _, point in points]
        assert all(draw == draws[0] for draw in draws[1:])


def test_uniform_quaternions_have_the_uniform_rotation_angle_distribution():
    u = np.random.default_rng(7).random((20_000, 3))
    q = np.array([uniform_quaternion(*row) for row in u])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-14) and np.all(q[:, 0] >= 0.0)
    assert stats.kstest(rotation_angle(q), angle_cdf).pvalue > 0.01
    # the classic bug: uniform Euler angles are not uniform rotations, and the same test sees it
    rng = np.random.default_rng(7)
    yaw, pitch, roll = rng.uniform(-np.pi, np.pi, 20_000), rng.uniform(-np.pi / 2, np.pi / 2, 20_000), \
        rng.uniform(-np.pi, np.pi, 20_000)
    cy, sy, cp, sp, cr, sr = np.cos(yaw / 2), np.sin(yaw / 2), np.cos(pitch / 2), np.sin(pitch / 2), \
        np.cos(roll / 2), np.sin(roll / 2)
    q0 = cr * cp * cy + sr * sp * sy
    assert stats.kstest(2.0 * np.arccos(np.abs(q0)), angle_cdf).pvalue < 1e-6


def test_uniform_quaternions_cover_all_axes_evenly():
    u = np.random.default_rng(11).random((20_000, 3))
    q = np.array([uniform_quaternion(*row) for row in u])
    # a uniform rotation maps a fixed vector to a uniform direction: each component uniform on [-1, 1]
    x = 1.0 - 2.0 * (q[:, 2] ** 2 + q[:, 3] ** 2)  # first column of R(q), x component
    assert stats.kstest(x, stats.uniform(-1.0, 2.0).cdf).pvalue > 0.01


def test_sampled_initial_attitudes_are_uniform_on_so3():
    scenario = scenario_with({"initial_attitude": "uniform_so3"})
    q = np.array([draw_sample(scenario, i).q_OB for i in range(3000)])
    assert stats.kstest(rotation_angle(q), angle_cdf).pvalue > 0.01


def test_rate_directions_are_uniform_on_the_sphere():
    u = np.random.default_rng(3).random((20_000, 2))
    d = np.array([uniform_direction(*row) for row in u])
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    for k in range(3):
        assert stats.kstest(d[:, k], stats.uniform(-1.0, 2.0).cdf).pvalue > 0.01


def test_normal_quantiles():
    u = np.linspace(0.001, 0.999, 999)
    plain = Normal(2.2, 0.22)
    assert [plain.quantile(p) for p in u] == pytest.approx(stats.norm(2.2, 0.22).ppf(u), rel=1e-12)
    truncated = Normal(0.95, 0.1, 0.0, 1.0)
    expected = stats.truncnorm((0.0 - 0.95) / 0.1, (1.0 - 0.95) / 0.1, loc=0.95, scale=0.1).ppf(u)
    assert [truncated.quantile(p) for p in u] == pytest.approx(expected, rel=1e-9)
    assert math.isfinite(plain.quantile(0.0)) and truncated.quantile(0.0) >= 0.0


def test_truth_cd_draws_match_table_1():
    scenario = scenario_with({"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22}})
    cd = np.array([draw_sample(scenario, i).cd for i in range(4000)])
    assert cd.mean() == pytest.approx(2.2, abs=0.02) and cd.std() == pytest.approx(0.22, rel=0.05)
    assert stats.kstest(cd, stats.norm(2.2, 0.22).cdf).pvalue > 0.01


def test_normal_cdf_and_quantile_agree_with_scipy_special():
    """The standard-library Φ and Φ⁻¹ behind every normal and log-normal draw (no scipy.special import on the
    sample path) against scipy.special.ndtr / ndtri: both tails, the clamped probabilities 2⁻⁵³ and 1 − 2⁻⁵³."""
    from scipy.special import ndtr as scipy_ndtr, ndtri as scipy_ndtri

    from shiftmass.simulation.scenario.sections import ndtr, ndtri

    x = np.linspace(-37.0, 8.0, 4501)
    ours = np.array([ndtr(float(v)) for v in x])
    np.testing.assert_allclose(ours, scipy_ndtr(x), rtol=1e-12, atol=0.0)
    assert ndtr(-np.inf) == 0.0 and ndtr(np.inf) == 1.0
    p = np.concatenate([[2.0**-53, 1e-12, 1e-6, 0.5, 1.0 - 1e-6, 1.0 - 2.0**-53],
                        np.random.default_rng(3).random(2000)])
    np.testing.assert_allclose([ndtri(float(v)) for v in p], scipy_ndtri(p), rtol=1e-14, atol=1e-300)
